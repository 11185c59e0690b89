/* A routine that fails: STRESS(2) becomes NaN at point NOEL = PROPS(2) once TIME(1) passes
 * PROPS(1); elastic (K = G = 1e9) before. */
#include <math.h>
#include "umat.h"

void umat_(UMAT_ARGS) {
    (void)statev; (void)ddsdde; (void)sse; (void)spd; (void)scd; (void)rpl; (void)ddsddt;
    (void)drplde; (void)drpldt; (void)stran; (void)dtime; (void)temp; (void)dtemp;
    (void)predef; (void)dpred; (void)cmname; (void)ndi; (void)nshr; (void)nstatv;
    (void)nprops; (void)coords; (void)drot; (void)pnewdt; (void)celent; (void)dfgrd0;
    (void)dfgrd1; (void)npt; (void)layer; (void)kspt; (void)kstep; (void)kinc;
    (void)cmname_len; (void)ntens;
    double sigma_n[6];
    for (int c = 0; c < 6; ++c) sigma_n[c] = stress[c];
    hooke_increment(1e9, 1e9, sigma_n, dstran, stress);
    if (time[0] > props[0] && *noel == (int)props[1]) stress[1] = NAN;
}
