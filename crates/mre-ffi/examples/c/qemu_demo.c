/* The closed-loop demo in C on the Cortex-M4F (QEMU mps2-an386, newlib + semihosting): the
 * controller (mre_init/mre_step from the Rust staticlib) against the test plant, El Centro
 * from flash, every 5 ms; prints the FNV-1a hash of the current sequence, which must equal
 * the Rust firmware's (firmware/qemu-m4f/expected-summary.txt).
 * Built with -DMRE_DEMO_NMPC it runs the second controller, nmpc (mre_nmpc_init /
 * mre_nmpc_step), and its hash must equal the Rust nmpc firmware's
 * (firmware/qemu-m4f/expected-summary-nmpc.txt).
 * Build: make ffi-c (arm-none-eabi-gcc -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffp-contract=off). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "elcentro.h" /* generated: ELCENTRO[], ELCENTRO_LEN (m/s², dt = 0.01 s) */
#include "mre.h"

#ifdef MRE_DEMO_NMPC
static MreNmpcController ctl; /* the controller's storage, in .bss */
#define DEMO_NAME "c_demo_nmpc"
#define CTL_SIZE_OK (mre_nmpc_controller_size() == MRE_NMPC_CONTROLLER_SIZE)
#define CTL_INIT mre_nmpc_init
#define CTL_STEP mre_nmpc_step
#else
static MreController ctl; /* the controller's storage, in .bss */
#define DEMO_NAME "c_demo"
#define CTL_SIZE_OK (mre_controller_size() == MRE_CONTROLLER_SIZE)
#define CTL_INIT mre_init
#define CTL_STEP mre_step
#endif
static MrePlant plant;

/* If a panic were reachable (the no-panic build shows it is not), Rust calls this: a
 * product drives the coil to 0 A here, then resets. */
__attribute__((noreturn)) void mre_panic_hook(void) {
    printf("panic: coil set to 0 A\n");
    exit(2);
}

/* Ground acceleration at half-millisecond j, as the Rust demo computes it (f32). */
static float ground(uint32_t j) {
    const uint32_t per = 20;
    uint32_t i = j / per, r = j % per;
    if (i + 1 < ELCENTRO_LEN) {
        float a = ELCENTRO[i], b = ELCENTRO[i + 1];
        return a + ((float)r / (float)per) * (b - a);
    }
    if (i < ELCENTRO_LEN && r == 0) return ELCENTRO[i];
    return 0.0f;
}

int main(void) {
    if (!CTL_SIZE_OK || mre_controller_align() != MRE_CONTROLLER_ALIGN) {
        printf("error: mre.h does not match the library\n");
        return 1;
    }
    if (CTL_INIT(&ctl) != MRE_OK || mre_plant_init(&plant) != MRE_OK) {
        printf("error: init failed\n");
        return 1;
    }
    uint64_t hash = 0xcbf29ce484222325ull;
    uint32_t steps = 0, fallbacks = 0, n = (ELCENTRO_LEN - 1) * 10;
    float current = 0.0f, peak_current = 0.0f;
    for (uint32_t k = 0; k <= n; k++) {
        float t = (float)k * 1e-3f;
        float ag = ground(2 * k);
        if (k % 5 == 0) {
            MreMeasurement m;
            MreCommand c;
            mre_plant_measure(&plant, t, ag, &m);
            MreStatus s = CTL_STEP(&ctl, &m, &c);
            if (s != MRE_OK && s != MRE_FALLBACK) {
                printf("error: mre_step status %d at step %lu\n", (int)s, (unsigned long)steps);
                return 1;
            }
            fallbacks += (s == MRE_FALLBACK);
            current = c.current_a;
            if (current > peak_current) peak_current = current;
            uint32_t bits;
            memcpy(&bits, &current, 4);
            for (int b = 0; b < 4; b++) {
                hash ^= (bits >> (8 * b)) & 0xffu;
                hash *= 0x00000100000001b3ull;
            }
            steps++;
        }
        if (k < n) {
            float g[3] = {ag, ground(2 * k + 1), ground(2 * k + 2)};
            mre_plant_step(&plant, 1e-3f, current, g);
        }
    }
    printf(DEMO_NAME " steps=%lu fallbacks=%lu peak_current_ma=%ld\n", (unsigned long)steps,
           (unsigned long)fallbacks, (long)(peak_current * 1000.0f + 0.5f));
    printf("hash=%08lx%08lx\n", (unsigned long)(hash >> 32), (unsigned long)(hash & 0xffffffffu));
    return 0;
}
