/*
 * test_c3d_words.c — the writer's 4th point word (c3d_priv.h):
 * c3d_word_from_residual() gives what round(res / |scale|) clamped to
 * 0..255 gives, computed with floor() as the rule is written (it
 * truncates instead of calling floor: the same for 0 <= q < 256), bit for
 * bit: on every pair of 19 special values (0, -0, denormal, 255.5, 256,
 * huge, inf, NaN, negative) and on 2 million random pairs of floats, half
 * of them with the residual near a multiple of the scale.
 */
#include "c3d/c3d_priv.h"

#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint32_t next32(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 32);
}

/* The rule as written: floor, then the clamps. */
static float word_ref(float res, float as)
{
    if (!(res >= 0))
        return -1.0f;
    double q = as > 0 ? floor((double)res / as + 0.5) : 0.0;
    if (!(q >= 0))
        q = 0;
    if (q > 255)
        q = 255;
    return (float)q;
}

static int same(float a, float b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

int main(void)
{
    static const float special[] = {0.0f, -0.0f, 1e-45f, 1e-38f, 1e-30f, 0.01f, 0.1f,
                                    0.5f, 1.0f, 83.3f, 255.49f, 255.5f, 256.0f, 1e30f,
                                    3.4e38f, INFINITY, NAN, -1.0f, -INFINITY};
    size_t ns = sizeof special / sizeof special[0];
    long bad_ref = 0, n_ref = 0;
    for (size_t i = 0; i < ns; i++)
        for (size_t j = 0; j < ns; j++) {
            n_ref++;
            bad_ref += !same(c3d_word_from_residual(special[i], special[j]),
                             word_ref(special[i], special[j]));
        }
    for (int k = 0; k < 2000000; k++) { /* random bit patterns, any float */
        uint32_t a = next32(), b = next32();
        float res, as;
        memcpy(&res, &a, sizeof res);
        memcpy(&as, &b, sizeof as);
        if (k & 1) /* and residuals near a multiple of the scale */
            res = (float)(next32() % 300) * as * (1.0f + (float)((int)(next32() % 9) - 4) * 1e-7f);
        n_ref++;
        bad_ref += !same(c3d_word_from_residual(res, as), word_ref(res, as));
    }
    CHECK_MSG(bad_ref == 0, "c3d_word_from_residual differs from floor's rule in %ld of %ld",
              bad_ref, n_ref);
    CHECK(n_ref > 2000000);
    return test_finish();
}
