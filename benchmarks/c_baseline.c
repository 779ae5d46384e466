/*
 * c_baseline.c - the paper scenario's closed loop as hand-written scalar C.
 *
 * The comparison of issue #17: one simulation run of the paper structure
 * (flexible joint in normal form, premises z1 and z2 with three triangular
 * sets each, nine rules, the paper law with the exact dead-zone inverse,
 * the series-parallel estimator and the adaptive laws with the b_min
 * projection, classic RK4) written the way a C programmer writes it for the
 * one model they study: scalars, fixed arrays of 53 doubles, only the four
 * rules that can fire visited, nothing allocated in the loop. The
 * operations and their order are tsfuzzy's (crates/tsfuzzy/src/sim/kernel.rs
 * and the core functions it calls), so the trajectory is bit-identical to
 * `tsfuzzy run`'s. benchmarks/c_baseline.py writes the parameter file,
 * builds this, runs it and compares the CSVs.
 *
 * Build:  cc -O3 -march=native -ffp-contract=off -o c_baseline c_baseline.c -lm
 *
 *   -ffp-contract=off is required: GCC (in its default GNU C mode) fuses
 *   a * b + c into one FMA instruction wherever the target has FMA (any
 *   -march=native of the last ten years), and a fused multiply-add rounds
 *   once where the separate operations round twice, so the numbers change.
 *   Rust never contracts. No -ffast-math either (it reorders sums).
 *   sin and cos are glibc's (-lm), the functions Rust's f64::sin/cos call.
 *
 * Usage:  c_baseline PARAMS OUT.csv [--time N]
 *
 *   Runs the loop once, writing the recorded rows to OUT.csv (rows at step 0,
 *   every record_every-th step, the last step, and the step of a divergence;
 *   tsfuzzy's trajectory.csv columns; every number "%.17g", so it reads back
 *   exactly), and prints one "summary" line (the metrics tsfuzzy's
 *   summary.json has). With --time N it then runs the loop N more times
 *   without output - each recorded row still computed (u, v, h included)
 *   into a row buffer and into the metrics, as tsfuzzy's
 *   `paper_run_no_output` bench records its 1,001 rows into a null sink -
 *   and prints the best and median wall time of one run in ms
 *   (clock_gettime(CLOCK_MONOTONIC) around each run).
 *
 * PARAMS: whitespace-separated numbers ('#' starts a comment to the end of
 * the line), 108 in this order:
 *
 *    4  plant: MgL I J k                (g = MgL/I, ki = k/I, kj = k/J,
 *                                        b = k/(I J) computed here, as
 *                                        tsfuzzy's Coefficients do)
 *    3  true dead-zone: m br bl
 *    3  the controller's dead-zone model: m br bl
 *    4  a_d[4]
 *    4  p1[4]                           (the last row of P)
 *    6  peaks: z1's three, then z2's three (ascending)
 *    9  gamma_a[9]
 *    9  gamma_b[9]
 *    9  b_min[9]
 *    3  step h, steps N, record_every   (N and record_every integers)
 *   53  y0 = [z(4) | zhat(4) | a_hat (rule-major 9 x 4) | b_hat(9)]
 *    1  divergence limit
 *
 * Only <stdio.h>, <stdlib.h>, <math.h>, <string.h>, <time.h>; C99.
 */
/* clock_gettime and CLOCK_MONOTONIC under -std=c99 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NY 53    /* 4 plant + 4 zhat + 36 a_hat + 9 b_hat */
#define NR 9     /* rules */
#define IA 8     /* a_hat_i starts at IA + 4 i */
#define IB 44    /* b_hat_i at IB + i */
#define NCOL 70  /* t, z(4), zhat(4), e(4), u, phi, v, a_hat(36), b_hat(9), h(9) */
#define NPARAM 108

/* everything fixed before the loop starts */
typedef struct {
    double g, ki, kj, b;    /* MgL/I, k/I, k/J, k/(I J) */
    double tm, tbr, tbl;    /* the actuator's dead-zone */
    double mm, mbr, mbl;    /* the controller's model of it */
    double ad[4], p1[4], pk[6];
    double ga[NR], gb[NR], bmin[NR];
    double h;
    unsigned long long n, every;
    double y0[NY];
    double limit;
} Params;

/* the rule weights h and the rules that may be non-zero */
typedef struct {
    double h[NR];
    int live[NR]; /* live[0..nlive) in rule order */
    int nlive;    /* 4, or 9 after the general weights (a NaN premise) */
} Weights;

/* the metrics of summary.json, over the recorded rows (src/metrics.rs) */
typedef struct {
    int have_prev;
    double t0, z0, u0, threshold;
    double iae, ise, tv, max_u;
    int settled;
    double settled_since;
    unsigned long long rows;
} Metrics;

/* ---------------------------------------------------------------- weights */

/* Grade of set k (0, 1, 2) of the triangular partition c[0] < c[1] < c[2]
 * with saturating shoulders (core membership.rs triangular_partition). */
static inline double tri3(const double *c, int k, double v)
{
    double ck = c[k];
    if (v <= ck) {
        if (k == 0)
            return 1.0;
        double l = c[k - 1];
        return v <= l ? 0.0 : (v - l) / (ck - l);
    }
    if (k == 2)
        return 1.0;
    double r = c[k + 1];
    return v >= r ? 0.0 : (r - v) / (r - ck);
}

/* The general weights (a NaN premise): every rule from its own grades,
 * the sum over all nine, every h_i divided by it (core rules.rs
 * weights_per_rule, then normalized_weights). */
static void weights_general(Weights *w, const double *pk, double v0, double v1)
{
    double sum = 0.0;
    for (int i = 0; i < NR; i++) {
        double g1 = tri3(pk + 3, i % 3, v1);
        double g0 = tri3(pk, i / 3, v0);
        double prod = g0 * g1;
        w->h[i] = prod;
        sum += prod;
    }
    for (int i = 0; i < NR; i++) {
        w->h[i] /= sum;
        w->live[i] = i;
    }
    w->nlive = NR;
}

/* h_i(z) (paper eq. 1, 2): each premise's interval [c_j, c_j+1), its two
 * grades, the four rules they form in rule order, their sum, h_i = w_i/sum. */
static inline void weights(Weights *w, const double *pk, double v0, double v1)
{
    if (isnan(v0) || isnan(v1)) {
        weights_general(w, pk, v0, v1);
        return;
    }
    int j0 = pk[1] <= v0, j1 = pk[4] <= v1;
    double lo0 = tri3(pk, j0, v0), hi0 = tri3(pk, j0 + 1, v0);
    double lo1 = tri3(pk + 3, j1, v1), hi1 = tri3(pk + 3, j1 + 1, v1);
    /* the last call's live rules back to 0 */
    for (int q = 0; q < w->nlive; q++)
        w->h[w->live[q]] = 0.0;
    int base = 3 * j0 + j1;
    double w00 = lo0 * lo1, w01 = lo0 * hi1, w10 = hi0 * lo1, w11 = hi0 * hi1;
    double sum = 0.0;
    sum += w00;
    sum += w01;
    sum += w10;
    sum += w11;
    w->live[0] = base;
    w->live[1] = base + 1;
    w->live[2] = base + 3;
    w->live[3] = base + 4;
    w->nlive = 4;
    if (isfinite(sum) && sum != 0.0) {
        w->h[base] = w00 / sum;
        w->h[base + 1] = w01 / sum;
        w->h[base + 3] = w10 / sum;
        w->h[base + 4] = w11 / sum;
    } else {
        /* every h_i divided, as the general code does (never for finite z) */
        w->h[base] = w00;
        w->h[base + 1] = w01;
        w->h[base + 3] = w10;
        w->h[base + 4] = w11;
        for (int i = 0; i < NR; i++) {
            w->h[i] /= sum;
            w->live[i] = i;
        }
        w->nlive = NR;
    }
}

/* ------------------------------------------------------ law and estimator */

/* The paper law's v (eq. 12) and the estimator's sums (eq. 8) in one pass
 * over the live rules with h_i != 0: num = (a_d - a_hat_i) . z; the
 * estimator's (a_hat_i - a_d) . z is exactly -num (a zero sum is +0 both
 * ways; a NaN sum is recomputed, as negation would flip its sign). */
static inline void law_sums(const Params *p, const Weights *w, const double *y,
                            double z0, double z1, double z2, double z3, int nlive,
                            double *v_out, double *corr_out, double *bsum_out)
{
    double v = 0.0, corr = 0.0, bsum = 0.0;
    for (int q = 0; q < nlive; q++) {
        int i = w->live[q];
        double hi = w->h[i];
        if (hi == 0.0)
            continue;
        const double *a = y + IA + 4 * i;
        double bi = y[IB + i];
        double num = 0.0;
        num += (p->ad[0] - a[0]) * z0;
        num += (p->ad[1] - a[1]) * z1;
        num += (p->ad[2] - a[2]) * z2;
        num += (p->ad[3] - a[3]) * z3;
        v += hi * num / (p->mm * bi);
        double d;
        if (num == 0.0) {
            d = 0.0;
        } else if (isnan(num)) {
            d = 0.0;
            d += (a[0] - p->ad[0]) * z0;
            d += (a[1] - p->ad[1]) * z1;
            d += (a[2] - p->ad[2]) * z2;
            d += (a[3] - p->ad[3]) * z3;
        } else {
            d = -num;
        }
        corr += hi * d;
        bsum += hi * bi;
    }
    *v_out = v;
    *corr_out = corr;
    *bsum_out = bsum;
}

/* u from v through the exact inverse of the model dead-zone */
static inline double inverse_exact(const Params *p, double v)
{
    if (v > 0.0)
        return v + p->mbr;
    if (v < 0.0)
        return v + p->mbl;
    return 0.0;
}

/* the actuator's output Phi(u) (eq. 3) */
static inline double dz_output(double m, double br, double bl, double u)
{
    if (u >= br)
        return m * (u - br);
    if (u <= bl)
        return m * (u - bl);
    return 0.0;
}

/* psi(u) of eq. 6 for the model dead-zone */
static inline double psi_model(const Params *p, double u)
{
    if (u >= p->mbr)
        return -p->mbr;
    if (u <= p->mbl)
        return -p->mbl;
    return -u;
}

/* the weights at z = y[0..4], the paper law's v and the estimator's sums
 * over the live rules (all nine after the general weights), and u through
 * the exact inverse: the right-hand side's and a recorded row's command */
static inline double command(const Params *p, Weights *w, const double *y,
                             double *v, double *corr, double *bsum)
{
    double z0 = y[0], z1 = y[1], z2 = y[2], z3 = y[3];
    weights(w, p->pk, z0, z1);
    if (w->nlive == 4)
        law_sums(p, w, y, z0, z1, z2, z3, 4, v, corr, bsum);
    else
        law_sums(p, w, y, z0, z1, z2, z3, NR, v, corr, bsum);
    return inverse_exact(p, *v);
}

/* ---------------------------------------------------------- right-hand side */

/* y' at ys into dy: the plant driven by Phi(u), the estimator (eq. 8), the
 * adaptive laws with the projection (eq. 11, 13, 14). */
static inline void rhs(const Params *p, Weights *w, const double *ys, double *dy)
{
    double z0 = ys[0], z1 = ys[1], z2 = ys[2], z3 = ys[3];
    double v, corr, bsum;
    double u = command(p, w, ys, &v, &corr, &bsum);
    /* the plant in normal form (eq. 16): a(z) + b Phi(u) */
    double phi = dz_output(p->tm, p->tbr, p->tbl, u);
    double s0 = sin(z0), c0 = cos(z0);
    dy[0] = z1;
    dy[1] = z2;
    dy[2] = z3;
    dy[3] = p->g * s0 * (z1 * z1 - p->kj) - z2 * (p->ki + p->kj + p->g * c0) + p->b * phi;
    /* eq. 8 */
    double upsi = u + psi_model(p, u);
    double phi_hat = p->mm * upsi;
    double zh0 = ys[4], zh1 = ys[5], zh2 = ys[6], zh3 = ys[7];
    dy[4] = zh1;
    dy[5] = zh2;
    dy[6] = zh3;
    /* a_d . zhat: Rust's f64 sum starts from -0.0, which leaves the first
     * term as it is, so no leading +0.0 here */
    double last = p->ad[0] * zh0 + p->ad[1] * zh1 + p->ad[2] * zh2 + p->ad[3] * zh3;
    last += corr + bsum * phi_hat;
    dy[7] = last;
    /* eq. 13, 14: s = p1 . (z - zhat) */
    double s = 0.0;
    s += p->p1[0] * (z0 - zh0);
    s += p->p1[1] * (z1 - zh1);
    s += p->p1[2] * (z2 - zh2);
    s += p->p1[3] * (z3 - zh3);
    /* a rule with h_i = 0: gamma_i 0 s = 0 s, the same signed zero for every
     * such rule (the projection leaves a zero derivative alone) */
    double g0 = 0.0 * s;
    double i0 = g0 * z0, i1 = g0 * z1, i2 = g0 * z2, i3 = g0 * z3, ib = g0 * upsi;
    for (int i = 0; i < NR; i++) {
        double *da = dy + IA + 4 * i;
        da[0] = i0;
        da[1] = i1;
        da[2] = i2;
        da[3] = i3;
        dy[IB + i] = ib;
    }
    for (int q = 0; q < w->nlive; q++) {
        int i = w->live[q];
        double hi = w->h[i];
        if (hi == 0.0)
            continue;
        double g = p->ga[i] * hi * s;
        double *da = dy + IA + 4 * i;
        da[0] = g * z0;
        da[1] = g * z1;
        da[2] = g * z2;
        da[3] = g * z3;
        /* the projection of eq. 11, sign(0) = +1 */
        double bi = ys[IB + i];
        double db = p->gb[i] * hi * s * upsi;
        double side = bi >= 0.0 ? 1.0 : -1.0;
        if (fabs(bi) <= p->bmin[i] && db * side < 0.0)
            db = 0.0;
        dy[IB + i] = db;
    }
}

/* ------------------------------------------------------------------ loop */

static double k1[NY], k2[NY], k3[NY], k4[NY], st[NY];

/* one RK4 step of size h (core rk4.rs), then the b_hat clip of scheme 11
 * step 4 (core robust.rs clip: b_hat_i keeps the side it had at the start
 * of the step; with the paper's laws only this part of it applies) */
static inline void advance(const Params *p, Weights *w, double *y)
{
    double h = p->h, half = 0.5 * h, sixth = h / 6.0;
    double b_start[NR];
    memcpy(b_start, y + IB, sizeof b_start);
    rhs(p, w, y, k1);
    for (int i = 0; i < NY; i++)
        st[i] = y[i] + half * k1[i];
    rhs(p, w, st, k2);
    for (int i = 0; i < NY; i++)
        st[i] = y[i] + half * k2[i];
    rhs(p, w, st, k3);
    for (int i = 0; i < NY; i++)
        st[i] = y[i] + h * k3[i];
    rhs(p, w, st, k4);
    for (int i = 0; i < NY; i++)
        y[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    for (int i = 0; i < NR; i++) {
        double side = b_start[i] >= 0.0 ? 1.0 : -1.0;
        if (y[IB + i] * side < p->bmin[i])
            y[IB + i] = side * p->bmin[i];
    }
}

/* the first component that is NaN or beyond the limit, or -1 */
static inline int first_bad(const double *y, double limit)
{
    int bad = 0;
    for (int i = 0; i < NY; i++)
        bad |= !(fabs(y[i]) <= limit);
    if (!bad)
        return -1;
    for (int i = 0; i < NY; i++)
        if (!(fabs(y[i]) <= limit))
            return i;
    return -1;
}

/* the recorded row at step k: u, v and h evaluated at the current state */
static inline double fill_row(const Params *p, Weights *w, const double *y,
                              unsigned long long k, double *row)
{
    double v, corr, bsum;
    double u = command(p, w, y, &v, &corr, &bsum);
    row[0] = (double)k * p->h;
    for (int j = 0; j < 4; j++) {
        row[1 + j] = y[j];
        row[5 + j] = y[4 + j];
        row[9 + j] = y[j] - y[4 + j];
    }
    row[13] = u;
    row[14] = dz_output(p->tm, p->tbr, p->tbl, u);
    row[15] = v;
    memcpy(row + 16, y + IA, 45 * sizeof(double)); /* a_hat, b_hat */
    memcpy(row + 61, w->h, NR * sizeof(double));
    return u;
}

static inline void observe(Metrics *m, double t, double z1, double u)
{
    if (!m->have_prev) {
        m->threshold = 0.02 * fabs(z1);
    } else {
        double dt = t - m->t0;
        m->iae += 0.5 * (fabs(m->z0) + fabs(z1)) * dt;
        m->ise += 0.5 * (m->z0 * m->z0 + z1 * z1) * dt;
        m->tv += fabs(u - m->u0);
    }
    if (isnan(u) || fabs(u) > m->max_u)
        m->max_u = fabs(u);
    if (fabs(z1) <= m->threshold) {
        if (!m->settled) {
            m->settled = 1;
            m->settled_since = t;
        }
    } else {
        m->settled = 0;
    }
    m->have_prev = 1;
    m->t0 = t;
    m->z0 = z1;
    m->u0 = u;
    m->rows++;
}

static const char *COLUMNS =
    "t,z1,z2,z3,z4,zhat1,zhat2,zhat3,zhat4,e1,e2,e3,e4,u,phi,v,"
    "a_hat_1_1,a_hat_1_2,a_hat_1_3,a_hat_1_4,a_hat_2_1,a_hat_2_2,a_hat_2_3,a_hat_2_4,"
    "a_hat_3_1,a_hat_3_2,a_hat_3_3,a_hat_3_4,a_hat_4_1,a_hat_4_2,a_hat_4_3,a_hat_4_4,"
    "a_hat_5_1,a_hat_5_2,a_hat_5_3,a_hat_5_4,a_hat_6_1,a_hat_6_2,a_hat_6_3,a_hat_6_4,"
    "a_hat_7_1,a_hat_7_2,a_hat_7_3,a_hat_7_4,a_hat_8_1,a_hat_8_2,a_hat_8_3,a_hat_8_4,"
    "a_hat_9_1,a_hat_9_2,a_hat_9_3,a_hat_9_4,"
    "b_hat_1,b_hat_2,b_hat_3,b_hat_4,b_hat_5,b_hat_6,b_hat_7,b_hat_8,b_hat_9,"
    "h_1,h_2,h_3,h_4,h_5,h_6,h_7,h_8,h_9\n";

static double row[NCOL];

/* One run from y0: rows at step 0, every `every`-th step, step N and a
 * divergence, into `out` when it is not NULL, and into the metrics.
 * Returns the steps taken; *bad_out is the diverged component or -1. */
static unsigned long long run(const Params *p, FILE *out, Metrics *m, double *y, int *bad_out)
{
    Weights w;
    memset(&w, 0, sizeof w);
    for (int i = 0; i < NR; i++)
        w.live[i] = i;
    w.nlive = NR; /* every h_i 0: the first call clears all nine */
    memset(m, 0, sizeof *m);
    memcpy(y, p->y0, sizeof p->y0);
    unsigned long long k = 0, n = p->n, every = p->every;
    int bad = first_bad(y, p->limit);
    for (;;) {
        int over = bad >= 0 || k == n;
        if (k % every == 0 || over) {
            double u = fill_row(p, &w, y, k, row);
            if (out) {
                for (int c = 0; c < NCOL; c++)
                    fprintf(out, c ? ",%.17g" : "%.17g", row[c]);
                fputc('\n', out);
            }
            observe(m, row[0], row[1], u);
        }
        if (over)
            break;
        advance(p, &w, y);
        k++;
        bad = first_bad(y, p->limit);
    }
    *bad_out = bad;
    return k;
}

/* ------------------------------------------------------------- set-up */

static int read_params(const char *path, Params *p)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "c_baseline: cannot open %s\n", path);
        return 0;
    }
    double v[NPARAM];
    int nv = 0;
    char tok[128];
    int c;
    for (;;) {
        c = fgetc(f);
        if (c == EOF)
            break;
        if (c == '#') {
            while (c != EOF && c != '\n')
                c = fgetc(f);
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r')
            continue;
        int len = 0, too_long = 0;
        while (c != EOF && c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '#') {
            if (len < (int)sizeof tok - 1)
                tok[len++] = (char)c;
            else
                too_long = 1;
            c = fgetc(f);
        }
        tok[len] = 0;
        if (too_long) {
            fprintf(stderr, "c_baseline: %s: a token longer than %d characters\n", path,
                    (int)sizeof tok - 1);
            fclose(f);
            return 0;
        }
        if (c == '#')
            ungetc(c, f);
        char *end;
        double x = strtod(tok, &end);
        if (*end || nv >= NPARAM) {
            fprintf(stderr, "c_baseline: %s: %s\n", path,
                    *end ? "not a number" : "more than 108 numbers");
            fclose(f);
            return 0;
        }
        v[nv++] = x;
    }
    fclose(f);
    if (nv != NPARAM) {
        fprintf(stderr, "c_baseline: %s: %d numbers, expected %d\n", path, nv, NPARAM);
        return 0;
    }
    const double *q = v;
    double mgl = q[0], ii = q[1], jj = q[2], kk = q[3];
    q += 4;
    p->g = mgl / ii;
    p->ki = kk / ii;
    p->kj = kk / jj;
    p->b = kk / (ii * jj);
    p->tm = q[0], p->tbr = q[1], p->tbl = q[2];
    q += 3;
    p->mm = q[0], p->mbr = q[1], p->mbl = q[2];
    q += 3;
    memcpy(p->ad, q, sizeof p->ad);
    q += 4;
    memcpy(p->p1, q, sizeof p->p1);
    q += 4;
    memcpy(p->pk, q, sizeof p->pk);
    q += 6;
    memcpy(p->ga, q, sizeof p->ga);
    q += NR;
    memcpy(p->gb, q, sizeof p->gb);
    q += NR;
    memcpy(p->bmin, q, sizeof p->bmin);
    q += NR;
    p->h = q[0];
    if (!(q[1] >= 0.0 && q[1] <= 1e15 && q[1] == floor(q[1]) && q[2] >= 1.0 && q[2] <= 1e15
          && q[2] == floor(q[2]))) {
        fprintf(stderr, "c_baseline: %s: steps and record_every must be integers (>= 0, >= 1)\n", path);
        return 0;
    }
    p->n = (unsigned long long)q[1];
    p->every = (unsigned long long)q[2];
    q += 3;
    memcpy(p->y0, q, sizeof p->y0);
    q += NY;
    p->limit = q[0];
    return 1;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

volatile double sink; /* keeps the timed runs' results alive */

int main(int argc, char **argv)
{
    long reps = 0;
    const char *params = NULL, *csv = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--time") && i + 1 < argc) {
            reps = strtol(argv[++i], NULL, 10);
        } else if (!params) {
            params = argv[i];
        } else if (!csv) {
            csv = argv[i];
        } else {
            params = NULL;
            break;
        }
    }
    if (!params || !csv || reps < 0) {
        fprintf(stderr, "usage: c_baseline PARAMS OUT.csv [--time N]\n");
        return 2;
    }
    static Params p;
    if (!read_params(params, &p))
        return 2;
    FILE *out = fopen(csv, "wb");
    if (!out) {
        fprintf(stderr, "c_baseline: cannot write %s\n", csv);
        return 2;
    }
    static char buf[1 << 16];
    setvbuf(out, buf, _IOFBF, sizeof buf);
    fputs(COLUMNS, out);
    double y[NY];
    Metrics m;
    int bad;
    unsigned long long steps = run(&p, out, &m, y, &bad);
    if (fclose(out) != 0) {
        fprintf(stderr, "c_baseline: writing %s failed\n", csv);
        return 2;
    }
    printf("summary steps=%llu rows=%llu diverged=%d component=%d max_abs_u=%.17g iae_z1=%.17g "
           "ise_z1=%.17g total_variation_u=%.17g settling_time_z1=",
           steps, m.rows, bad >= 0, bad, m.max_u, m.iae, m.ise, m.tv);
    if (m.settled && bad < 0)
        printf("%.17g\n", m.settled_since);
    else
        printf("none\n");
    if (reps > 0) {
        double *ts = malloc((size_t)reps * sizeof *ts);
        if (!ts)
            return 2;
        for (long r = 0; r < reps; r++) {
            double t0 = now_s();
            run(&p, NULL, &m, y, &bad);
            ts[r] = now_s() - t0;
            sink = m.iae + y[0] + row[NCOL - 1];
        }
        qsort(ts, (size_t)reps, sizeof *ts, cmp_double);
        double med = reps % 2 ? ts[reps / 2] : 0.5 * (ts[reps / 2 - 1] + ts[reps / 2]);
        printf("time runs=%ld best_ms=%.4f median_ms=%.4f\n", reps, 1e3 * ts[0], 1e3 * med);
        free(ts);
    }
    return 0;
}
