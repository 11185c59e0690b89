/* Elastic Correspondence kept in the state variables: STATEV(1..6) is this routine's own copy
 * of the stress, STATEV(7) counts the calls of the point. It ignores the STRESS it is given,
 * so the result is right only if peridigm hands every call the STATEV of the last accepted
 * step. PROPS(1) = K, PROPS(2) = G; NSTATV must be 7. */
#include "umat.h"

void umat_(UMAT_ARGS) {
    (void)ddsdde; (void)sse; (void)spd; (void)scd; (void)rpl; (void)ddsddt; (void)drplde;
    (void)drpldt; (void)stran; (void)time; (void)dtime; (void)temp; (void)dtemp;
    (void)predef; (void)dpred; (void)cmname; (void)ndi; (void)nshr; (void)nprops;
    (void)coords; (void)drot; (void)pnewdt; (void)celent; (void)dfgrd0; (void)dfgrd1;
    (void)noel; (void)npt; (void)layer; (void)kspt; (void)kstep; (void)kinc;
    (void)cmname_len;
    if (*ntens != 6 || *nstatv != 7) return;
    double sigma[6];
    hooke_increment(props[0], props[1], statev, dstran, sigma);
    for (int c = 0; c < 6; ++c) {
        statev[c] = sigma[c];
        stress[c] = sigma[c];
    }
    statev[6] += 1.0;
}
