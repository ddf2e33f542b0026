/* Example firmware program: one inverse-dynamics step of the generated PUMA (--real float), printed through
 * semihosting as "= <what> <index> <count>" and then one IEEE-754 bit pattern per line (decode.py reads it). */
#include "saha_puma.h"
#include "semihost.h"

#define N SAHA_PUMA_DOF

int main(void)
{
    const float q[N] = {0.25f, -0.5f, 0.75f, 0.125f, -0.25f, 0.5f};
    const float qd[N] = {0.5f, 0.25f, -0.125f, 1.0f, -0.5f, 0.0f};
    const float qdd[N] = {-1.0f, 0.5f, 0.25f, 0.0f, 0.75f, -0.25f};
    float tau[N];
    int i;

    saha_puma_inverse_dynamics(q, qd, qdd, tau);
    sh_puts("= inverse_dynamics 0 6\n");
    for (i = 0; i < N; ++i) {
        sh_put_float(tau[i]);
    }
    return 0;
}
