/* Host C test of the C API (mpc-nn and nmpc): sizes, status codes, null and misaligned storage, a bad input,
 * a short closed loop against the test plant, and reset reproducing it. Built and run by
 * `make ffi-c` against the host staticlib. Exits non-zero on the first failed check. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "mre.h"

static int failures = 0;
#define CHECK(cond)                                                   \
    do {                                                              \
        if (!(cond)) {                                                \
            printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);    \
            failures++;                                               \
        }                                                             \
    } while (0)

static MreController ctl;
static MreNmpcController nctl;
static MrePlant plant;

/* 400 periods (2 s) of a 2 Hz ground motion at 2 m/s^2 through plant and controller; fills
 * currents[] and returns the number of fallbacks. */
static int loop_currents_with(int nmpc, float *currents, int periods) {
    int fallbacks = 0;
    CHECK(mre_plant_init(&plant) == MRE_OK);
    float current = 0.0f;
    for (int k = 0; k < periods * 5; k++) {
        float t = (float)k * 1e-3f;
        float ag = 2.0f * sinf(2.0f * 3.14159265f * 2.0f * t);
        if (k % 5 == 0) {
            MreMeasurement m;
            MreCommand c;
            CHECK(mre_plant_measure(&plant, t, ag, &m) == MRE_OK);
            MreStatus s = nmpc ? mre_nmpc_step(&nctl, &m, &c) : mre_step(&ctl, &m, &c);
            CHECK(s == MRE_OK || s == MRE_FALLBACK);
            fallbacks += (s == MRE_FALLBACK);
            CHECK(c.current_a >= 0.0f && c.current_a <= 6.0f);
            /* mpc-nn asks for a force; nmpc for a current only (NaN force, no inverse). */
            CHECK(nmpc ? (isnan(c.force_desired_n) && c.inverse_out_of_range == 0) : isfinite(c.force_desired_n));
            current = c.current_a;
            currents[k / 5] = current;
        }
        float t1 = (float)(k + 1) * 1e-3f, th = t + 0.5e-3f;
        float g[3] = {ag, 2.0f * sinf(2.0f * 3.14159265f * 2.0f * th), 2.0f * sinf(2.0f * 3.14159265f * 2.0f * t1)};
        CHECK(mre_plant_step(&plant, 1e-3f, current, g) == MRE_OK);
    }
    return fallbacks;
}

static int loop_currents(float *currents, int periods) { return loop_currents_with(0, currents, periods); }

/* nmpc through the C API: sizes, refusals, a bad input, and a closed loop that reset reproduces. */
static void test_nmpc(void) {
    CHECK(mre_nmpc_controller_size() == MRE_NMPC_CONTROLLER_SIZE);
    CHECK(sizeof(MreNmpcController) == MRE_NMPC_CONTROLLER_SIZE);
    CHECK(_Alignof(MreNmpcController) == MRE_CONTROLLER_ALIGN);
    MreMeasurement m = {0.0f, {1e-3f, 2e-3f, 3e-3f}, {0.01f, 0.02f, 0.03f}, 0.5f};
    MreCommand c;
    CHECK(mre_nmpc_step(&nctl, &m, &c) == MRE_NOT_INITIALISED);
    CHECK(c.current_a == 0.0f);
    CHECK(mre_nmpc_step(NULL, &m, &c) == MRE_NULL_POINTER);
    CHECK(mre_nmpc_step(&nctl, NULL, &c) == MRE_NULL_POINTER);
    CHECK(mre_nmpc_step(&nctl, &m, NULL) == MRE_NULL_POINTER);
    CHECK(mre_nmpc_init(NULL) == MRE_NULL_POINTER);
    CHECK(mre_nmpc_reset(&nctl) == MRE_NOT_INITIALISED);
    static MreNmpcController two[2];
    CHECK(mre_nmpc_init((MreNmpcController *)((char *)&two[0] + 4)) == MRE_MISALIGNED);
    CHECK(mre_nmpc_init(&nctl) == MRE_OK);
    CHECK(mre_nmpc_step(&nctl, &m, &c) == MRE_OK);
    CHECK(c.current_a >= 0.0f && c.current_a <= 6.0f);
    MreMeasurement bad = m;
    bad.x[0] = INFINITY;
    CHECK(mre_nmpc_step(&nctl, &bad, &c) == MRE_INPUT_NOT_FINITE);
    CHECK(c.current_a == 0.0f);
    static float first[400], second[400];
    CHECK(mre_nmpc_reset(&nctl) == MRE_OK);
    int fb1 = loop_currents_with(1, first, 400);
    CHECK(mre_nmpc_reset(&nctl) == MRE_OK);
    int fb2 = loop_currents_with(1, second, 400);
    CHECK(fb1 == fb2);
    CHECK(fb1 == 0);
    CHECK(memcmp(first, second, sizeof first) == 0);
    float peak = 0.0f;
    for (int i = 0; i < 400; i++) peak = first[i] > peak ? first[i] : peak;
    CHECK(peak > 0.5f); /* the controller does act */
    printf("host C test (nmpc): peak current %.3f A, %d fallbacks\n", peak, fb1);
}

int main(void) {
    CHECK(mre_controller_size() == MRE_CONTROLLER_SIZE);
    CHECK(mre_controller_align() == MRE_CONTROLLER_ALIGN);
    CHECK(sizeof(MreController) == MRE_CONTROLLER_SIZE);
    CHECK(_Alignof(MreController) == MRE_CONTROLLER_ALIGN);

    MreMeasurement m = {0.0f, {1e-3f, 2e-3f, 3e-3f}, {0.01f, 0.02f, 0.03f}, 0.5f};
    MreCommand c;
    /* Before init, with null pointers, misaligned: refused, safe command. */
    CHECK(mre_step(&ctl, &m, &c) == MRE_NOT_INITIALISED);
    CHECK(c.current_a == 0.0f);
    CHECK(mre_step(NULL, &m, &c) == MRE_NULL_POINTER);
    CHECK(mre_step(&ctl, NULL, &c) == MRE_NULL_POINTER);
    CHECK(mre_step(&ctl, &m, NULL) == MRE_NULL_POINTER);
    CHECK(mre_init(NULL) == MRE_NULL_POINTER);
    CHECK(mre_reset(&ctl) == MRE_NOT_INITIALISED);
    static MreController two[2];
    CHECK(mre_init((MreController *)((char *)&two[0] + 4)) == MRE_MISALIGNED);

    CHECK(mre_init(&ctl) == MRE_OK);
    CHECK(mre_step(&ctl, &m, &c) == MRE_OK);
    CHECK(c.current_a >= 0.0f && c.current_a <= 6.0f);

    /* A NaN measurement: the safe command (0 A) and its status. */
    MreMeasurement bad = m;
    bad.v[1] = NAN;
    CHECK(mre_step(&ctl, &bad, &c) == MRE_INPUT_NOT_FINITE);
    CHECK(c.current_a == 0.0f);
    CHECK(isnan(c.force_desired_n));

    /* A closed loop, then reset and the same loop again: identical currents. */
    static float first[400], second[400];
    CHECK(mre_reset(&ctl) == MRE_OK);
    int fb1 = loop_currents(first, 400);
    CHECK(mre_reset(&ctl) == MRE_OK);
    int fb2 = loop_currents(second, 400);
    CHECK(fb1 == fb2);
    CHECK(memcmp(first, second, sizeof first) == 0);
    float peak = 0.0f;
    for (int i = 0; i < 400; i++) peak = first[i] > peak ? first[i] : peak;
    CHECK(peak > 0.5f); /* the controller does act */
    test_nmpc();
    printf("host C test: peak current %.3f A, %d fallbacks, %d failed checks\n", peak, fb1, failures);
    return failures != 0;
}
