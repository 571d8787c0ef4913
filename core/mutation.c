/*
 * mutation.c - Deb's bounded polynomial mutation (mutation.h).
 */
#include "mutation.h"

#include <math.h>

double qc_mutation_poly(double y, double lo, double hi, double eta, double u)
{
    const double w = hi - lo, e1 = eta + 1.0;
    double dq;
    if (u < 0.5) {
        double t = 1.0 - (y - lo) / w; /* 1 - distance to lo, normalised */
        dq = pow(2.0 * u + (1.0 - 2.0 * u) * pow(t, e1), 1.0 / e1) - 1.0;
    } else {
        double t = 1.0 - (hi - y) / w;
        dq = 1.0 - pow(2.0 * (1.0 - u) + 2.0 * (u - 0.5) * pow(t, e1), 1.0 / e1);
    }
    double z = y + dq * w;
    return z < lo ? lo : z > hi ? hi : z;
}
