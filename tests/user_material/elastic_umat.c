/* Elastic Correspondence as a user routine: PROPS(1) = K, PROPS(2) = G; the stress increment
 * from DSTRAN (the unrotated rate of deformation times the step) added to STRESS. */
#include "umat.h"

void umat_(UMAT_ARGS) {
    (void)statev; (void)ddsdde; (void)sse; (void)spd; (void)scd; (void)rpl; (void)ddsddt;
    (void)drplde; (void)drpldt; (void)stran; (void)time; (void)dtime; (void)temp;
    (void)dtemp; (void)predef; (void)dpred; (void)cmname; (void)ndi; (void)nshr;
    (void)nstatv; (void)nprops; (void)coords; (void)drot; (void)pnewdt; (void)celent;
    (void)dfgrd0; (void)dfgrd1; (void)noel; (void)npt; (void)layer; (void)kspt; (void)kstep;
    (void)kinc; (void)cmname_len;
    if (*ntens != 6) return;
    double sigma_n[6];
    for (int c = 0; c < 6; ++c) sigma_n[c] = stress[c];
    hooke_increment(props[0], props[1], sigma_n, dstran, stress);
}
