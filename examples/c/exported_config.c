/*
 * The C API configured from a header written by `tsfuzzy export --lang c`:
 * the design was solved on the host; the target only includes the numbers.
 *
 *   cargo run --release -- export scenarios/chen-yu.toml --lang c --out chen_yu.h
 *   cargo build --release -p tsfuzzy-ffi
 *   gcc -O2 -std=c99 -Wall -Wextra -I. -Icrates/tsfuzzy-ffi/include \
 *       examples/c/exported_config.c target/release/libtsfuzzy_ffi.a -lm -lpthread -ldl
 *
 * Takes one controller step from z = (z1, z2, z3, z4) (default 0.1 0.2 0.3
 * 0.4) and prints u, v and the b_hat after the step, to 17 digits.
 */
#include <stdio.h>
#include <stdlib.h>

#include "tsfuzzy.h"
#include "chen_yu.h"

int main(int argc, char **argv) {
    double z[CHEN_YU_N] = {0.1, 0.2, 0.3, 0.4};
    static double storage[4096];
    static TsfuzzyController ctl; /* zeroed: static */
    TsfuzzyConfig cfg = chen_yu_config();
    TsfuzzyOutput out;
    double b_hat[CHEN_YU_R];
    size_t need = 0;
    char msg[256];
    int i;
    for (i = 0; i < CHEN_YU_N && i + 1 < argc; i++) z[i] = atof(argv[i + 1]);
    if (tsfuzzy_storage_len(&cfg, &need) != TSFUZZY_STATUS_OK || need > 4096) return 1;
    if (tsfuzzy_init(&ctl, &cfg, storage, need) != TSFUZZY_STATUS_OK) {
        tsfuzzy_error_message(&ctl, msg, sizeof msg);
        fprintf(stderr, "init: %s\n", msg);
        return 1;
    }
    if (tsfuzzy_step(&ctl, z, chen_yu_sample_period, &out) != TSFUZZY_STATUS_OK) return 1;
    if (tsfuzzy_estimates(&ctl, NULL, NULL, b_hat, NULL) != TSFUZZY_STATUS_OK) return 1;
    printf("u %.17g v %.17g\nb_hat", out.u, out.v);
    for (i = 0; i < CHEN_YU_R; i++) printf(" %.17g", b_hat[i]);
    printf("\n");
    return 0;
}
