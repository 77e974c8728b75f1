/* test_species_inhib.c - the thrombin inactivation k_in of sph/sph_species.h
 * (an extension beyond Table 2) against closed forms: pure decay, the linear
 * pt -> th -> out chain, the bulk's threshold k_crit (never activating
 * above it over the experiment's 30 min, activating below it when the
 * closed form says), the bound platelets' ceiling below activation (bp -> ap0),
 * the down-crossing of C_th* as thrombin decays, the
 * explicit update failing at a large k_in dt next to the stable one
 * holding, Phi not multiplying k_in, and the exponential form's second
 * order on Table 2's bulk with k_in (against a fine-dt run).
 */
#include "sph/sph_species.h"
#include "tests/check.h"

#include <stdio.h>

enum { EULER = 0, EXPMID = 1 };

static int step(const sph_species_params *p, int meth, double amp, double dt, double c[SPH_NSPECIES])
{
    return meth == EULER ? sph_species_step_euler(p, amp, dt, c) : sph_species_step_expmid(p, amp, dt, c);
}

static void zero(double c[SPH_NSPECIES])
{
    int s;
    for (s = 0; s < SPH_NSPECIES; s++) c[s] = 0.0;
}

/* The chain pt -a-> th -k-> out from pt0, th0 (a != k or a == k). */
static double chain_th(double a, double k, double pt0, double th0, double t)
{
    double f = fabs(a - k) > 1e-12 * (a + k) ? a * pt0 / (k - a) * (exp(-a * t) - exp(-k * t))
                                             : a * pt0 * t * exp(-a * t);
    return th0 * exp(-k * t) + f;
}

/* First t with chain_th = thr on its rising side (bisection; -1: none before
 * the peak). The peak of pt0 a (e^{-at} - e^{-kt}) / (k - a) is at
 * ln(k / a) / (k - a). */
static double chain_cross(double a, double k, double pt0, double thr)
{
    double lo = 0.0, hi = log(k / a) / (k - a), m;
    int it;
    if (chain_th(a, k, pt0, 0.0, hi) < thr) return -1.0;
    for (it = 0; it < 200; it++) {
        m = 0.5 * (lo + hi);
        if (chain_th(a, k, pt0, 0.0, m) >= thr) hi = m; else lo = m;
    }
    return hi;
}

/* Runs n steps of dt; returns the first failing status (SPH_OK if none). */
static int advance(const sph_species_params *p, int meth, double amp, double dt, long n, double c[SPH_NSPECIES])
{
    long k;
    int st, first = SPH_OK;
    for (k = 0; k < n; k++)
        if ((st = step(p, meth, amp, dt, c)) != SPH_OK && first == SPH_OK) first = st;
    return first;
}

/* 1. pt = 0, no platelets: th = th0 e^{-k t}, with Phi 1 and 1e5 (Phi does
 * not multiply k_in). Euler first order; the exponential form exact. */
static void test_decay(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], S[SPH_NSPECIES], th0 = 10.0 * SPH_SPECIES_NM, T = 1.0, ex, e[4], amp;
    int m, k, meth;
    sph_species_params_default(&p);
    p.k_in = 2.0;
    ex = th0 * exp(-p.k_in * T);
    for (m = 0; m < 2; m++) {
        amp = m ? 1e5 : 1.0;
        zero(c);
        c[SPH_TH] = th0;
        sph_species_source(&p, amp, c, S);
        CHECK_NEAR(S[SPH_TH], -p.k_in * th0, 1e-15 * p.k_in * th0);
        CHECK(S[SPH_PT] == 0.0);
        for (meth = 0; meth < 2; meth++) {
            for (k = 0; k < 4; k++) {
                double dt = 0.1 / (1 << k);
                zero(c);
                c[SPH_TH] = th0;
                CHECK_EQ_INT(advance(&p, meth, amp, dt, (long)(T / dt + 0.5), c), SPH_OK);
                e[k] = fabs(c[SPH_TH] - ex) / ex;
            }
            if (meth == EXPMID) {
                printf("decay Phi %g expmid: rel err %.2e %.2e %.2e %.2e (exact form)\n", amp, e[0], e[1], e[2],
                       e[3]);
                for (k = 0; k < 4; k++) CHECK(e[k] < 1e-13);
            } else {
                printf("decay Phi %g euler: rel err %.2e .. %.2e, orders %.3f %.3f %.3f\n", amp, e[0], e[3],
                       log2(e[0] / e[1]), log2(e[1] / e[2]), log2(e[2] / e[3]));
                for (k = 0; k < 3; k++) CHECK(fabs(log2(e[k] / e[k + 1]) - 1.0) < 0.1);
            }
        }
    }
}

/* 2. A prothrombin reservoir with rp fixed below activation (ap = 0, fg = 0:
 * no fibrin, no bound platelets; C_th* raised so k_ap stays off): th' = a pt
 * - k th, pt' = -a pt, a = amp k_th_rp C_rp. Both a < k, a > k and a = k. */
static void test_chain(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], pt0 = 1400.0 * SPH_SPECIES_NM, T = 2.0, a, amp[3] = {1000.0, 5000.0, 0}, e[4];
    int j, k, meth;
    sph_species_params_default(&p);
    p.c_th_star = 1.0; /* [mol/m^3], above pt0: k_ap never on */
    p.k_in = 3.0;
    amp[2] = p.k_in / (p.k_th_rp * 2e8 * SPH_SPECIES_PER_ML); /* a = k */
    for (j = 0; j < 3; j++) {
        a = amp[j] * p.k_th_rp * 2e8 * SPH_SPECIES_PER_ML;
        for (meth = 0; meth < 2; meth++) {
            double ex = chain_th(a, p.k_in, pt0, 0.0, T), ept = 0.0;
            for (k = 0; k < 4; k++) {
                double dt = 0.02 / (1 << k);
                zero(c);
                c[SPH_PT] = pt0;
                c[SPH_RP] = 2e8 * SPH_SPECIES_PER_ML;
                CHECK_EQ_INT(advance(&p, meth, amp[j], dt, (long)(T / dt + 0.5), c), SPH_OK);
                e[k] = fabs(c[SPH_TH] - ex) / ex;
                if (meth == EXPMID && fabs(c[SPH_PT] / (pt0 * exp(-a * T)) - 1.0) > ept)
                    ept = fabs(c[SPH_PT] / (pt0 * exp(-a * T)) - 1.0);
                CHECK(c[SPH_RP] == 2e8 * SPH_SPECIES_PER_ML);
            }
            if (meth == EXPMID) {
                printf("chain a %.3f k %.1f expmid: th rel err %.2e .. %.2e, pt %.2e (th %.4g nM)\n", a, p.k_in,
                       e[0], e[3], ept, ex / SPH_SPECIES_NM);
                for (k = 0; k < 4; k++) CHECK(e[k] < 1e-12);
                CHECK(ept < 1e-12);
            } else {
                printf("chain a %.3f k %.1f euler: th rel err %.2e .. %.2e, orders %.3f %.3f %.3f\n", a, p.k_in,
                       e[0], e[3], log2(e[0] / e[1]), log2(e[1] / e[2]), log2(e[2] / e[3]));
                for (k = 0; k < 3; k++) CHECK(fabs(log2(e[k] / e[k + 1]) - 1.0) < 0.1);
            }
        }
    }
}

/* First time [s] th reaches C_th* (linear between step ends), -1 if never
 * within T; *th_max the largest th seen, *rp_end the final rp. */
static double activation(const sph_species_params *p, const double c0[SPH_NSPECIES], double dt, double T,
                         double *th_max, double *rp_end)
{
    double c[SPH_NSPECIES], prev, t_act = -1.0;
    long n = (long)(T / dt + 0.5), k;
    int s;
    for (s = 0; s < SPH_NSPECIES; s++) c[s] = c0[s];
    *th_max = c[SPH_TH];
    for (k = 0; k < n; k++) {
        prev = c[SPH_TH];
        if (sph_species_step_expmid(p, 1.0, dt, c) != SPH_OK) return -2.0;
        if (c[SPH_TH] > *th_max) *th_max = c[SPH_TH];
        if (t_act < 0 && c[SPH_TH] >= p->c_th_star)
            t_act = (k + (p->c_th_star - prev) / (c[SPH_TH] - prev)) * dt;
    }
    *rp_end = c[SPH_RP];
    return t_act;
}

/* 3. The threshold. k_crit from Table 2 by hand (U/ml = 8.83 nM), then the
 * bulk at rest at 1.1 and 0.9 k_crit: never activating over 1800 s above,
 * activating at the chain's crossing time below. */
static void test_threshold(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], kc, kc_hand, th_max, rp_end, t, t_hi, t_lo, a_hi, a_lo, pt0;
    double u_ml = 0.324e-6 / 36.7e3 / 1e-6; /* [mol/m^3] per U/ml */
    sph_species_params_default(&p);
    pt0 = p.c_init[SPH_PT];
    kc = sph_species_k_crit(&p, p.c_init);
    /* (6.5e-10 U/PLT/s/uM 2e8 /ml + 3.69e-10 1e7) 1.4 uM = U/ml/s, over 0.911 nM */
    kc_hand = (6.5e-10 * 2e8 + 3.69e-10 * 1e7) * 1.4 * u_ml / 9.11e-7;
    printf("k_crit %.5f 1/s (by hand %.5f), P0 %.4f nM/s\n", kc, kc_hand, kc * p.c_th_star / SPH_SPECIES_NM);
    CHECK_NEAR(kc, kc_hand, 1e-12 * kc_hand);
    /* Table 2's bulk, 1.1 k_crit, 30 min: below C_th*, no platelet activated. */
    p.k_in = 1.1 * kc;
    t = activation(&p, p.c_init, 1e-2, 1800.0, &th_max, &rp_end);
    printf("bulk at 1.1 k_crit over 1800 s: activation %g, th max %.4f C_th* (bound P0 / k = %.4f), rp %.6g /ml\n",
           t, th_max / p.c_th_star, 1 / 1.1, rp_end / SPH_SPECIES_PER_ML);
    CHECK(t == -1.0);
    CHECK(th_max < p.c_th_star / 1.1);
    /* and from below: P(t) >= a_lo pt0 e^{-a_hi t} (a between a_lo = all ap
     * bound and a_hi = a(0)), so th >= a_lo / a_hi times the a_hi chain */
    a_hi = p.k_th_rp * p.c_init[SPH_RP] + p.k_th_ap * p.c_init[SPH_AP];
    a_lo = p.k_th_rp * p.c_init[SPH_RP];
    t = log(p.k_in / a_hi) / (p.k_in - a_hi);
    printf("  th max >= %.4f C_th* (the lower bound)\n", a_lo / a_hi * chain_th(a_hi, p.k_in, pt0, 0, t) /
           p.c_th_star);
    CHECK(th_max >= a_lo / a_hi * chain_th(a_hi, p.k_in, pt0, 0, t));
    CHECK(rp_end == p.c_init[SPH_RP]);
    /* 0.9 k_crit: rp-only blood (ap = 0, no bound platelets, a constant):
     * the crossing of the chain's closed form. */
    zero(c);
    c[SPH_PT] = pt0;
    c[SPH_FG] = p.c_init[SPH_FG];
    c[SPH_RP] = p.c_init[SPH_RP];
    p.k_in = 0.9 * sph_species_k_crit(&p, c);
    t_lo = chain_cross(p.k_th_rp * c[SPH_RP], p.k_in, pt0, p.c_th_star);
    t = activation(&p, c, 1e-4, 3.0, &th_max, &rp_end);
    printf("rp-only blood at 0.9 k_crit: activation %.6f s, closed form %.6f s\n", t, t_lo);
    CHECK(t_lo > 0);
    CHECK_NEAR(t, t_lo, 1e-5);
    CHECK(sph_species_k_crit(&p, c) * 1.1 * 0.9 > p.k_in); /* 1.1 k_crit of it never (as above) */
    /* Table 2's bulk at 0.9 k_crit: ap -> bp (fibrin forms below
     * activation) lowers a between a_hi = a(0) and a_lo (all ap bound), so
     * the crossing lies between the chain's crossings with the two. */
    p.k_in = 0.9 * kc;
    t_hi = chain_cross(a_hi, p.k_in, pt0, p.c_th_star);
    t_lo = chain_cross(a_lo, p.k_in, pt0, p.c_th_star);
    t = activation(&p, p.c_init, 1e-4, 5.0, &th_max, &rp_end);
    printf("bulk at 0.9 k_crit: activation %.4f s within [%.4f, %.4f] (a fixed, all ap bound; %s), rp at 5 s "
           "%.4g /ml\n", t, t_hi, t_lo, t_lo > 0 ? "both cross" : "the all-bound one never crosses",
           rp_end / SPH_SPECIES_PER_ML);
    CHECK(t >= t_hi);
    CHECK(t_lo < 0 || t <= t_lo);
    CHECK(t > 0);
    CHECK(rp_end < p.c_init[SPH_RP]); /* and platelets then activate */
}

/* 3b. The bound platelets' ceiling without activation, the reason the step's
 * C_bp* sits above the bulk's ap (doc/bfs_clot.md): below C_th* rp is never
 * activated, so ap + bp = ap0 (conservation) and the bulk's own fibrin binds
 * its ap until bp -> ap0 from below. A threshold C_bp* = ap0 (1e7 /ml) is
 * then the bulk's asymptote, met by any slow wall layer that gains a little ap
 * by diffusion; one between ap0 and rp0 + ap0 needs activation, which the
 * amplified (Phi 1e3) particle gets and the bulk does not. */
static void test_ceiling(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], ap0, rp0, bp_max = 0.0, bp1 = 0.0, bp2 = 0.0, cons = 0.0, t99 = -1.0, dt = 1e-3;
    long k, n = (long)(1800.0 / dt + 0.5);
    int s, st = SPH_OK;
    sph_species_params_default(&p);
    p.k_in = 2.0 * sph_species_k_crit(&p, p.c_init); /* bfs.c's default */
    ap0 = p.c_init[SPH_AP], rp0 = p.c_init[SPH_RP];
    for (s = 0; s < SPH_NSPECIES; s++) c[s] = p.c_init[s];
    for (k = 1; k <= n; k++) {
        if (st == SPH_OK) st = sph_species_step_expmid(&p, 1.0, dt, c);
        if (c[SPH_BP] > bp_max) bp_max = c[SPH_BP];
        if (fabs(c[SPH_AP] + c[SPH_BP] - ap0) / ap0 > cons) cons = fabs(c[SPH_AP] + c[SPH_BP] - ap0) / ap0;
        if (t99 < 0 && c[SPH_BP] >= 0.99 * ap0) t99 = k * dt;
        if (k == 1000) bp1 = c[SPH_BP];
        if (k == 2000) bp2 = c[SPH_BP];
    }
    printf("ceiling, bulk at 2 k_crit: bp / ap0 %.4f at 1 s, %.4f at 2 s, 0.99 at %.3f s, %.6f at 1800 s "
           "(max %.6f); rp %.6g /ml; |ap + bp - ap0| / ap0 <= %.1e\n", bp1 / ap0, bp2 / ap0, t99,
           c[SPH_BP] / ap0, bp_max / ap0, c[SPH_RP] / SPH_SPECIES_PER_ML, cons);
    CHECK_EQ_INT(st, SPH_OK);
    CHECK(c[SPH_RP] == rp0);             /* never activated */
    CHECK(cons < 1e-12);                  /* ap + bp conserved */
    CHECK(bp_max <= ap0 * (1 + 1e-12));   /* the ceiling */
    CHECK(c[SPH_BP] > 0.999 * ap0);       /* and it is reached */
    CHECK(t99 > 0 && t99 < 5.0);          /* within the step's run time */
    /* Phi = 1e3 (the step clot's surface): activated, bp far above ap0 */
    for (s = 0; s < SPH_NSPECIES; s++) c[s] = p.c_init[s];
    for (k = 1; k <= 2000; k++)
        if (st == SPH_OK) st = sph_species_step_expmid(&p, 1e3, dt, c);
    CHECK_EQ_INT(st, SPH_OK);
    printf("  Phi 1e3 for 2 s: bp / ap0 %.2f (rp0 + ap0 = %.0f ap0), rp %.4g /ml\n", c[SPH_BP] / ap0,
           (rp0 + ap0) / ap0, c[SPH_RP] / SPH_SPECIES_PER_ML);
    CHECK(c[SPH_BP] > 2.0 * ap0);
    CHECK(c[SPH_BP] <= (rp0 + ap0) * (1 + 1e-12));
}

/* 4. Decay through C_th* from above (pt = 0, fg = 0): k_ap = Omega / t_act
 * while th = 2 C_th* e^{-k t} >= C_th*, 0 after; rp(T) = rp0 exp(-1 / (k
 * t_act)) once it has fallen below. dt = 0.3 puts the crossing (0.347 s)
 * inside a step. */
static void test_down(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], rp0 = 2e8 * SPH_SPECIES_PER_ML, ex, e[4];
    int k;
    sph_species_params_default(&p);
    p.k_in = 2.0;
    ex = rp0 * exp(-1.0 / (p.k_in * p.t_act));
    for (k = 0; k < 4; k++) {
        double dt = 0.3 / (1 << k);
        zero(c);
        c[SPH_TH] = 2.0 * p.c_th_star;
        c[SPH_RP] = rp0;
        CHECK_EQ_INT(advance(&p, EXPMID, 1.0, dt, (long)(3.0 / dt + 0.5), c), SPH_OK);
        e[k] = fabs(c[SPH_RP] - ex) / ex;
        CHECK_NEAR(c[SPH_RP] + c[SPH_AP], rp0, 1e-14 * rp0);
    }
    printf("down-crossing: rp rel err %.2e %.2e %.2e %.2e, orders %.2f %.2f %.2f\n", e[0], e[1], e[2], e[3],
           log2(e[0] / e[1]), log2(e[1] / e[2]), log2(e[2] / e[3]));
    CHECK(e[0] < 1e-2);
    for (k = 0; k < 3; k++) CHECK(log2(e[k] / e[k + 1]) > 1.8);
}

/* 5. Stiff: k_in = 1e3 1/s at dt = 5 ms (k_in dt = 5). Euler overshoots
 * to negative thrombin at once; the exponential form stays on the chain's
 * closed form (rp-only blood below activation: a constant). */
static void test_stiff(void)
{
    sph_species_params p;
    double ce[SPH_NSPECIES], cx[SPH_NSPECIES], dt = 5e-3, a, th0, e = 0.0;
    int k, st_e, ok = 1;
    sph_species_params_default(&p);
    p.k_in = 1e3;
    zero(ce);
    ce[SPH_PT] = p.c_init[SPH_PT];
    ce[SPH_RP] = p.c_init[SPH_RP];
    ce[SPH_TH] = th0 = 0.5 * p.c_th_star;
    for (k = 0; k < SPH_NSPECIES; k++) cx[k] = ce[k];
    a = p.k_th_rp * ce[SPH_RP];
    st_e = sph_species_step_euler(&p, 1.0, dt, ce);
    printf("stiff k_in dt = %g: euler status %d, th %.3g C_th*\n", p.k_in * dt, st_e, ce[SPH_TH] / p.c_th_star);
    CHECK_EQ_INT(st_e, SPH_ERR_UNSTABLE);
    CHECK(ce[SPH_TH] < 0.0);
    for (k = 1; k <= 40; k++) {
        double ex;
        if (sph_species_step_expmid(&p, 1.0, dt, cx) != SPH_OK || !(cx[SPH_TH] >= 0.0)) ok = 0;
        ex = chain_th(a, p.k_in, p.c_init[SPH_PT], th0, k * dt);
        if (fabs(cx[SPH_TH] - ex) / ex > e) e = fabs(cx[SPH_TH] - ex) / ex;
    }
    printf("stiff: expmid 40 steps ok %d, th rel err vs closed form %.2e (th %.4g = P0 / k_in %.4g nM)\n", ok, e,
           cx[SPH_TH] / SPH_SPECIES_NM, a * p.c_init[SPH_PT] / p.k_in / SPH_SPECIES_NM);
    CHECK(ok);
    CHECK(e < 1e-12);
}

/* 6. Phi multiplies the production, not k_in: the steady thrombin of a
 * reservoir at rest is amp a pt / k_in (k_ap kept off). */
static void test_phi(void)
{
    sph_species_params p;
    double c[SPH_NSPECIES], amp = 100.0, ss;
    sph_species_params_default(&p);
    p.c_th_star = 1.0;
    p.k_in = 50.0;
    zero(c);
    c[SPH_PT] = p.c_init[SPH_PT];
    c[SPH_RP] = p.c_init[SPH_RP];
    CHECK_EQ_INT(advance(&p, EXPMID, amp, 1e-3, 1000, c), SPH_OK);
    /* quasi-steady: th = amp a pt(t) / (k_in - amp a) */
    ss = amp * p.k_th_rp * c[SPH_RP] * c[SPH_PT] / (p.k_in - amp * p.k_th_rp * c[SPH_RP]);
    printf("Phi %g: th %.6g nM, amp a pt / (k_in - amp a) %.6g nM\n", amp, c[SPH_TH] / SPH_SPECIES_NM,
           ss / SPH_SPECIES_NM);
    CHECK_NEAR(c[SPH_TH], ss, 1e-9 * ss);
}

static void test_params(void)
{
    sph_species_params p;
    sph_species_params_default(&p);
    CHECK(p.k_in == 0.0); /* Table 2 */
    CHECK_EQ_INT(sph_species_params_check(&p), SPH_OK);
    p.k_in = -1e-3;
    CHECK_EQ_INT(sph_species_params_check(&p), SPH_ERR_ARG);
    p.k_in = HUGE_VAL;
    CHECK_EQ_INT(sph_species_params_check(&p), SPH_ERR_NAN);
    p.k_in = 0.0 / 0.0 + 0.0 * p.k_fi;
    CHECK_EQ_INT(sph_species_params_check(&p), SPH_ERR_NAN);
}

/* 7. Order with varying coefficients: Table 2's bulk at 0.5 k_crit over
 * 2.5 s (fibrin forms, ap -> bp, thrombin crosses C_th* inside a step and
 * k_ap switches on), rp and fi against a dt = 1e-5 s run. Exponential
 * form only: Euler needs dt < 1e-4 s here (k_bp = 1e4 1/s once fibrin has
 * formed; tests/test_species.c). */
static void test_order(void)
{
    sph_species_params p;
    double ref[SPH_NSPECIES], c[SPH_NSPECIES], e[4], T = 2.5;
    int k, s;
    sph_species_params_default(&p);
    p.k_in = 0.5 * sph_species_k_crit(&p, p.c_init);
    for (s = 0; s < SPH_NSPECIES; s++) ref[s] = p.c_init[s];
    CHECK_EQ_INT(advance(&p, EXPMID, 1.0, 1e-5, (long)(T / 1e-5 + 0.5), ref), SPH_OK);
    CHECK(ref[SPH_RP] < 0.5 * p.c_init[SPH_RP]); /* activated */
    for (k = 0; k < 4; k++) {
        double dt = 0.01 / (1 << k); /* dt = 0.02 is not yet asymptotic: 1.75 there */
        for (s = 0; s < SPH_NSPECIES; s++) c[s] = p.c_init[s];
        CHECK_EQ_INT(advance(&p, EXPMID, 1.0, dt, (long)(T / dt + 0.5), c), SPH_OK);
        e[k] = fabs(c[SPH_RP] - ref[SPH_RP]) / (p.c_init[SPH_RP] - ref[SPH_RP]) +
               fabs(c[SPH_FI] - ref[SPH_FI]) / ref[SPH_FI];
    }
    printf("order, bulk at 0.5 k_crit, expmid: err %.2e %.2e %.2e %.2e, orders %.2f %.2f %.2f\n", e[0], e[1],
           e[2], e[3], log2(e[0] / e[1]), log2(e[1] / e[2]), log2(e[2] / e[3]));
    for (k = 0; k < 3; k++) CHECK(log2(e[k] / e[k + 1]) > 1.8);
}

int main(void)
{
    test_params();
    test_decay();
    test_chain();
    test_threshold();
    test_ceiling();
    test_down();
    test_stiff();
    test_phi();
    test_order();
    return CHECK_DONE();
}
