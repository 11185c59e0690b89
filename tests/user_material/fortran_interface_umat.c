/* The routine of the shared case UserMaterialFortranInterface (DLR's Peridigm fork). Its gold
 * was made with a routine the fork's public files do not contain (see docs/FEATURES.md); its
 * stresses are, to the last digit, the hypoelastic increment on the previous stress with
 * shear modulus G = PROPS(1) and no Lamé lambda (K = 2G/3): sigma_yy of step 1 is
 * 39992001.59968 = 2 * 1e11 * 99980.0039992 * 2e-9, sigma_xx stays at rounding level
 * (-1.86e-9 = one ulp of K tr(deps)), and sigma_xy / (d_xy dt) = 2e11. */
#include "umat.h"

void umat_(UMAT_ARGS) {
    (void)statev; (void)ddsdde; (void)sse; (void)spd; (void)scd; (void)rpl; (void)ddsddt;
    (void)drplde; (void)drpldt; (void)stran; (void)time; (void)dtime; (void)temp;
    (void)dtemp; (void)predef; (void)dpred; (void)cmname; (void)ndi; (void)nshr;
    (void)nstatv; (void)nprops; (void)coords; (void)drot; (void)pnewdt; (void)celent;
    (void)dfgrd0; (void)dfgrd1; (void)noel; (void)npt; (void)layer; (void)kspt; (void)kstep;
    (void)kinc; (void)cmname_len;
    if (*ntens != 6) return;
    double g = props[0];
    double sigma_n[6];
    for (int c = 0; c < 6; ++c) sigma_n[c] = stress[c];
    hooke_increment(2.0 * g / 3.0, g, sigma_n, dstran, stress);
}
