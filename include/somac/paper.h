/* somac/paper.h -- the numbers Tan et al. print, in one place: what the
 * tests, the examples and the reproduction report compare against.  Each
 * value is as printed, in the paper's units (noted per field); bounds are
 * the paper's "less than" / "greater than" statements.
 *
 * Ownership: static data of the library, read-only; safe from any thread.
 */
#ifndef SOMAC_PAPER_H
#define SOMAC_PAPER_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct somac_paper_numbers {
    double table1_kb[6];      /* Table I: k_b,1..6 [1e-5 N m/rad] */
    double table2_kb_star[6]; /* Table II: k_b* of the chosen springs [1e-5 N m/rad] */
    double table2_kc_star[6]; /* Table II: their measured k_c* [N/m] */
    double table2_ekb[6];     /* Table II: e_kb = |k_b* - k_b| / k_b [%] */
    double target[2];         /* lumen centre p_t (y, z) [mm] */
    double total_length;      /* N l_s + (N+1) l_m [mm] (with l_s rounded to 3.14 mm) */
    double sigma_max;         /* Fig. 5: max sigma_gamma over gamma [mm] */
    double dmax_max;          /* Fig. 5: max d_gamma,max over gamma [mm] */
    double field_sigma, field_dmax, field_shape;       /* Fig. 6 a-c, |B| 35..45 mT:
                                                          upper bounds [mm] */
    double distance_sigma, distance_dmax, distance_shape; /* Fig. 6 d-f, d_p 4..14 cm:
                                                             upper bounds [mm] */
    double efficiency_min;    /* Fig. 6 h, i: optimised bending and propulsion
                                 efficiency exceed it for gamma 30..180 deg */
} somac_paper_numbers;

extern const somac_paper_numbers somac_paper;

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_PAPER_H */
