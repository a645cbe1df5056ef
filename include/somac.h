/* somac.h -- public API of libsomac: the umbrella header, for callers who
 * want everything.  Each module has its own header under somac/, which
 * compiles on its own:
 *
 *   somac/core.h       status codes, design, context, solver options, stats, state
 *   somac/units.h      quantities with units ("40 mT" -> 0.04)
 *   somac/io.h         design files, "section.key=value", CSV tables
 *   somac/field.h      field sources: B and its gradient at a point
 *   somac/model.h      the planar model (eqs. 1-8)
 *   somac/analysis.h   shapes, stiffness design, advancement, pivot errors, efficiency
 *   somac/sweep.h      sensitivity sweeps and their CSV writer
 *   somac/reproduce.h  the paper's whole simulation section
 *   somac/spring.h     helical springs, catalogues, selection
 *   somac/paper.h      the numbers the paper prints (Tables I, II; Figs. 5, 6)
 *   somac/nav.h        airway phantoms, the catheter in the airway, tip camera,
 *                      lumen detection, visual-feedback navigation
 *   somac/measure.h    measurements, triangulation, registration, validation,
 *                      calibration, synthesis
 *   somac/push.h       propulsion transmission: a frictional push simulation
 *   somac/tolerance.h  manufacturing tolerance study: Monte Carlo, Sobol indices
 *
 * A planar kinetostatic model of a magnet-spring catheter (Tan et al.,
 * "Stiffness Optimization for Concentrated Bending in Magnetically Actuated
 * Catheters"), its equilibrium solver, the recursive gradient-stiffness design
 * (Section III-C) and steering-pivot advancement (Section IV-A).
 *
 * Conventions (README.md, "Model conventions"):
 *   - SI units everywhere: m, T, rad, N m, N m/rad.
 *   - Magnet 1 is the distal tip; spring n joins magnet n and magnet n+1.
 *   - In a state with t free segments, magnets 1..t are free and magnet t+1 is
 *     clamped at the world origin with its axis along +z.
 *   - Motion is in the y-z plane; a direction at angle phi is
 *     (0, -sin phi, cos phi); the field is |B| (0, -sin theta, cos theta).
 *
 * Memory: fixed-size results (states, designs, advancements, statistics) are
 * plain structs owned by the caller and filled in place.  Calls that return a
 * variable-size result allocate it and name the function that frees it:
 * somac_create() (somac_free), somac_sweep_run() (somac_sweep_free),
 * somac_reproduce() (somac_reproduction_free), somac_csv_read()
 * (somac_csv_free), somac_catalogue_read() (free), somac_measurements_read() and
 * somac_synthesize() (somac_measurements_free), somac_validate()
 * (somac_validation_free).  Some calls allocate working memory and free it
 * before returning: a stage solve that falls back to GSL's hybridsj (and so
 * every analysis built on stages), somac_reproduce(), somac_select_springs(),
 * somac_calibrate(), somac_synthesize().  Any of these may fail with
 * SOMAC_ENOMEM.  The library never prints, never exits, and keeps the text of
 * its last error on the context (somac_errmsg()).
 *
 * Threads: see somac/core.h.  In short, one context per thread for the calls
 * that take `somac *`; `const somac *` calls may share a context.
 */
#ifndef SOMAC_H
#define SOMAC_H

#include "somac/core.h"
#include "somac/units.h"
#include "somac/io.h"
#include "somac/field.h"
#include "somac/model.h"
#include "somac/analysis.h"
#include "somac/sweep.h"
#include "somac/reproduce.h"
#include "somac/spring.h"
#include "somac/measure.h"
#include "somac/batch.h"
#include "somac/paper.h"
#include "somac/push.h"
#include "somac/tolerance.h"
#include "somac/nav.h"
#include "somac/optimize.h"

#endif /* SOMAC_H */
