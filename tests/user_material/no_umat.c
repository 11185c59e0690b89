/* A library without the UMAT routine (it defines another name). */
void umat(double *stress) { stress[0] = 0.0; }
