/* somac.c -- the somac command: subcommand dispatch. */
#include <string.h>

#include "cli.h"

int cmd_tolerance(int argc, char **argv); /* cli/cmd/tolerance.h */

#ifndef SOMAC_VERSION_STRING
#define SOMAC_VERSION_STRING SOMAC_VERSION
#endif

static const char usage[] =
    "Usage: somac COMMAND [OPTIONS]\n"
    "\n"
    "Kinetostatic model and stiffness design of magnet-spring catheters\n"
    "(Tan et al., stiffness-optimised magnetically actuated catheter, SO-MAC).\n"
    "\n"
    "Commands:\n"
    "  design    recursive gradient-stiffness design (the paper's Table I)\n"
    "  shape     forward solve: spring angles for a field direction\n"
    "  advance   steering-pivot advancement toward a target direction\n"
    "  field     the source's field and gradient at a point, or a map\n"
    "  actuate   EPM poses or coil currents for an advancement\n"
    "  navigate  bronchoscopic navigation through an airway phantom (simulated)\n"
    "  sweep     sensitivity of the pivot and shape to design parameters\n"
    "  efficiency  bending and propulsion efficiency against a comparison\n"
    "  reproduce the paper's whole simulation section: tables, figures, report\n"
    "  spring    helical springs: stiffness, search, measured k_c (Section V)\n"
    "  select    springs from a catalogue for a design (Table II)\n"
    "  validate  measured shapes against the model; calibration (Section VI)\n"
    "  push      propulsion transmission: SO-MAC and ball chain on a frictional substrate\n"
    "  explore   the interactive explorer in the browser (WebAssembly page)\n"
    "  tolerance manufacturing tolerance study: Monte Carlo, Sobol indices\n"
    "  optimize  the best buildable design over free parameters (NLopt)\n"
    "\n"
    "Run 'somac COMMAND --help' for a command's options.\n"
    "  -h, --help       show this help\n"
    "  -V, --version    show the version\n"
    "\n"
    "Exit codes: 0 ok, 1 output/memory error, 2 usage, 3 bad input,\n"
    "4 solver did not converge, 5 impossible design.\n";

int cmd_push(int argc, char **argv); /* cli/cmd/push.c */
int cmd_explore(int argc, char **argv); /* cli/cmd/explore.c */

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    outdir_set_commit_hook(cli_csv_provenance); /* provenance.json beside CSV */
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help")) {
        fputs(usage, stdout);
        return EXIT_OK;
    }
    if (!strcmp(cmd, "-V") || !strcmp(cmd, "--version")) {
        printf("somac %s\n", SOMAC_VERSION_STRING);
        return EXIT_OK;
    }
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } cmds[] = {{"design", cmd_design}, {"shape", cmd_shape}, {"advance", cmd_advance},
                  {"sweep", cmd_sweep}, {"efficiency", cmd_efficiency},
                  {"reproduce", cmd_reproduce}, {"spring", cmd_spring},
                  {"select", cmd_select}, {"validate", cmd_validate},
                  {"push", cmd_push}, {"explore", cmd_explore},
                  {"field", cmd_field}, {"actuate", cmd_actuate},
                  {"tolerance", cmd_tolerance}, {"optimize", cmd_optimize},
                  {"navigate", cmd_navigate}};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        if (!strcmp(cmd, cmds[i].name))
            return cmds[i].run(argc - 1, argv + 1);
    cli_error("unknown command '%s' (try 'somac --help')", cmd);
    return EXIT_USAGE;
}
