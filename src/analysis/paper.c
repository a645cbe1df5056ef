/* paper.c -- the numbers the paper prints (somac/paper.h). */
#include "somac/paper.h"

const somac_paper_numbers somac_paper = {
    .table1_kb = {3.81, 13.37, 18.71, 21.28, 22.54, 23.17},
    .table2_kb_star = {3.96, 13.69, 18.24, 20.94, 21.54, 23.83},
    .table2_kc_star = {97.48, 265.93, 419.77, 489.73, 495.63, 548.49},
    .table2_ekb = {3.94, 2.39, 2.51, 1.60, 4.44, 2.85},
    .target = {-6.0, -80.0},
    .total_length = 32.84,
    .sigma_max = 0.13,
    .dmax_max = 0.33,
    .field_sigma = 0.35,
    .field_dmax = 0.85,
    .field_shape = 0.8,
    .distance_sigma = 0.14,
    .distance_dmax = 0.4,
    .distance_shape = 0.35,
    .efficiency_min = 0.8,
};
