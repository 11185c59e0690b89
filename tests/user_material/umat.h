/* The Abaqus UMAT argument list as Fortran passes it (every argument by reference), under the
 * symbol a Fortran compiler gives SUBROUTINE UMAT on Unix: umat_. Arrays are Fortran arrays:
 * STRESS(NTENS) in the Voigt order 11, 22, 33, 23, 13, 12. Shared by the test routines here
 * (systems/src/material/user_routine.rs, user_correspondence.rs describe what peridigm
 * passes). */
#ifndef PERIDIGM_TEST_UMAT_H
#define PERIDIGM_TEST_UMAT_H
#include <stddef.h>

#define UMAT_ARGS                                                                            \
    double *stress, double *statev, double *ddsdde, double *sse, double *spd, double *scd,  \
        double *rpl, double *ddsddt, double *drplde, double *drpldt, double *stran,         \
        double *dstran, double *time, double *dtime, double *temp, double *dtemp,           \
        double *predef, double *dpred, char *cmname, int *ndi, int *nshr, int *ntens,       \
        int *nstatv, double *props, int *nprops, double *coords, double *drot,              \
        double *pnewdt, double *celent, double *dfgrd0, double *dfgrd1, int *noel,          \
        int *npt, int *layer, int *kspt, int *kstep, int *kinc, size_t cmname_len

/* sigma += 2 G dev(deps) + K tr(deps) I on Voigt vectors, in the order of operations of
 * peridigm's Elastic Correspondence (systems/src/material/elastic_correspondence.rs), so the
 * two agree to rounding. */
static void hooke_increment(double k, double g, const double *sigma_n, const double *deps,
                            double *sigma) {
    double dil = deps[0] + deps[1] + deps[2];
    for (int c = 0; c < 6; ++c) {
        double dev = c < 3 ? deps[c] - dil / 3.0 : deps[c];
        sigma[c] = sigma_n[c] + 2.0 * g * dev;
        if (c < 3) sigma[c] += k * dil;
    }
}
#endif
