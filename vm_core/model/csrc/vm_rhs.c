/* The full right-hand side of SPEC 4 with its analytic Jacobian (the
 * reference mode's stiff adaptive solver calls these). */
#include <stdlib.h>
#include <string.h>
#include "vm_internal.h"

/* Af = 1 - exp(-((Y S f_eff)/(af nf))^nf) (SPEC 4) with its derivatives in
 * f_eff, S, Y and Lx; *om = 1 - Af without cancellation */
static double activation_af(const double *tp, double fe, double S, double Y, double Lx,
                            double dLx, double *om, double *d_fe, double *d_S,
                            double *d_Y, double *d_L)
{
    double nf = tp[VM_T_NF0] + tp[VM_T_NF1] * (1.0 / Lx - 1.0);
    double dnf = -tp[VM_T_NF1] / (Lx * Lx) * dLx;
    double z, lz, arg, q, dq;
    if (nf < VM_NF_MIN) { nf = VM_NF_MIN; dnf = 0.0; }
    if (fe <= 0.0 || S <= 0.0 || Y <= 0.0) {
        *om = 1.0; *d_fe = *d_S = *d_Y = *d_L = 0.0;
        return 0.0;
    }
    z = Y * S * fe / (tp[VM_T_AF] * nf);
    lz = log(z);
    arg = nf * lz;
    if (arg > VM_EXP_MAX) arg = VM_EXP_MAX;
    q = exp(arg);
    *om = exp(-q);
    dq = *om * nf * q;
    *d_fe = dq / fe;
    *d_S = dq / S;
    *d_Y = dq / Y;
    *d_L = *om * q * (lz - 1.0) * dnf;
    return -expm1(-q);
}

double vm_rhs(const vm_model *m, double lmt, double U, double fst,
              const double *y, double *dy, double *J)
{
    const double *G = m->G;
    const int strat = m->strat, nt = m->nt, nu = m->nu, n = vm_state_size(m);
    const int base = 3 + nt;
    const int jac = J != NULL;
    const double L = y[0], V = y[1], Ueff = y[2], KM = G[VM_G_KM];
    double dLc, Lc, dfse, fse, dfp1, fp1, dfp2, fp2;
    double *gl, *gl_L, *gl_V, *W, *dW, *dB, *dce, *buf;
    double fce, fce_L, fce_V, fes_B, fes_BL;
    int i, j, r, clipped;
#define JJ(a, b) J[(size_t)(a) * (size_t)n + (size_t)(b)]

    buf = (double *)calloc((size_t)(3 * nt + 2 * nu + 2 * n), sizeof(double));
    if (!buf) {    /* out of memory: NaN tells the solver */
        for (r = 0; r < n; r++) dy[r] = NAN;
        return NAN;
    }
    gl = buf; gl_L = gl + nt; gl_V = gl_L + nt;
    W = gl_V + nt; dW = W + nu; dB = dW + nu; dce = dB + n;
    if (jac) memset(J, 0, sizeof(double) * (size_t)n * (size_t)n);
    Lc = vm_clampL(L, &dLc);
    fse = vm_tendon(G, lmt, L, &dfse);
    fp1 = vm_pe1(G, L, V, &dfp1);
    fp2 = vm_pe2(G, L, &dfp2);
    /* L' = V */
    dy[0] = V;
    dy[2] = 0.0;
    if (jac) JJ(0, 1) = 1.0;
    /* yield, per fiber type: Y' = (1 - cY (1 - exp(-|V|/VY)) - Y)/TY */
    for (i = 0; i < nt; i++) {
        const double *tp = m->TP + i * VM_NTP;
        if (tp[VM_T_HASYIELD] > 0.5) {
            double ev, yt = vm_yield_target(tp, V, &ev);
            dy[3 + i] = (yt - y[3 + i]) / tp[VM_T_TY];
            if (jac) {
                double sg = V > 0 ? 1.0 : (V < 0 ? -1.0 : 0.0);
                JJ(3 + i, 3 + i) = -1.0 / tp[VM_T_TY];
                JJ(3 + i, 1) = -tp[VM_T_CY] * ev * sg / tp[VM_T_VY] / tp[VM_T_TY];
            }
        } else {
            dy[3 + i] = 0.0;
        }
    }
    /* per-type FL FV and its derivatives */
    for (i = 0; i < nt; i++) {
        const double *tp = m->TP + i * VM_NTP;
        double dfl, fl = vm_fl(tp, Lc, dLc, &dfl);
        double fvL, fvV, fv = vm_fv(tp, Lc, dLc, V, &fvL, &fvV);
        gl[i] = fl * fv;
        gl_L[i] = dfl * fv + fl * fvL;
        gl_V[i] = fl * fvV;
    }
    /* Natural Continuous: Ueff' = (U - Ueff)/T_U and the weights W_j (SPEC 3) */
    if (strat == VM_S_NC) {
        double TU = U >= Ueff ? VM_TU_RISE : VM_TU_FALL, dD;
        double D = vm_nc_denominator(Ueff, m->uthr, nu, &dD);
        dy[2] = (U - Ueff) / TU;
        if (jac) JJ(2, 2) = -1.0 / TU;
        for (j = 0; j < nu; j++) {
            if (Ueff >= m->uthr[j]) {
                W[j] = (Ueff - m->uthr[j]) / D;
                dW[j] = 1.0 / D - (Ueff - m->uthr[j]) * dD / (D * D);
            }
        }
    }
    fce = fp1;
    fce_L = dfp1;
    fce_V = G[VM_G_ETA];
    fes_B = fp1;
    fes_BL = dfp1;
    if (strat == VM_S_FES) { fce = 0.0; fce_L = 0.0; fce_V = 0.0; }
    for (j = 0; j < nu; j++) {
        const int ii = m->ut[j], k = base + 4 * j, iy = 3 + ii;
        const double *tp = m->TP + ii * VM_NTP;
        const double fint = y[k], feff = y[k + 1], S = y[k + 2], Leff = y[k + 3];
        const int hs = tp[VM_T_HASSAG] > 0.5, hy = tp[VM_T_HASYIELD] > 0.5;
        const double Su = hs ? S : 1.0, Yu = hy ? y[3 + ii] : 1.0;
        double fenv, target, fa, Lx, dLx, om, a_fe, a_S, a_Y, a_L, af;
        double Tf, tL = 0.0, tfe = 0.0, tS = 0.0, tY = 0.0, tLe = 0.0, r1, r2;
        if (strat == VM_S_FES) {
            fenv = fst / tp[VM_T_F05];
            if (fenv < 0.0) fenv = 0.0;
            target = U;
            fa = fenv;
        } else {
            fenv = vm_envelope(tp, m->uthr[j], U);
            target = fenv;
            fa = feff;
        }
        if (strat == VM_S_BC) {
            Lx = Leff; dLx = 1.0;
            if (Lx < VM_LCLAMP_LO) { Lx = VM_LCLAMP_LO; dLx = 0.0; }
        } else {
            Lx = Lc; dLx = dLc;
        }
        af = activation_af(tp, fa, Su, Yu, Lx, dLx, &om, &a_fe, &a_S, &a_Y, &a_L);
        if (strat == VM_S_FES) a_fe = 0.0;
        if (!hs) a_S = 0.0;
        if (!hy) a_Y = 0.0;
        /* rise and fall: Tf = Tf1 L^2 + Tf2 f_env while f_int >= f_eff,
         * else (Tf3 + Tf4 Af)/L (FES: Af of the fall branch 1 while U > 0) */
        if (fint - feff >= 0.0) {
            Tf = tp[VM_T_TF1] * Lc * Lc + tp[VM_T_TF2] * fenv;
            tL = 2.0 * tp[VM_T_TF1] * Lc * dLc;
        } else if (strat == VM_S_FES) {
            double afx = U > 0.0 ? 1.0 : 0.0;
            Tf = (tp[VM_T_TF3] + tp[VM_T_TF4] * afx) / Lc;
            tL = -Tf / Lc * dLc;
        } else {
            Tf = (tp[VM_T_TF3] + tp[VM_T_TF4] * af) / Lc;
            tL = -Tf / Lc * dLc;
            tfe = tp[VM_T_TF4] * a_fe / Lc;
            tS = tp[VM_T_TF4] * a_S / Lc;
            tY = tp[VM_T_TF4] * a_Y / Lc;
            if (strat == VM_S_BC) tLe = tp[VM_T_TF4] * a_L / Lc;
            else tL += tp[VM_T_TF4] * a_L / Lc;
        }
        if (Tf < VM_TF_MIN) {
            Tf = VM_TF_MIN;
            tL = tfe = tS = tY = tLe = 0.0;
        }
        /* f_int' = (f_env - f_int)/Tf, f_eff' = (f_int - f_eff)/Tf */
        r1 = target - fint;
        r2 = fint - feff;
        dy[k] = r1 / Tf;
        dy[k + 1] = r2 / Tf;
        /* sag: S' = (aS - S)/TS, aS = aS2 when f_eff >= 0.1 else aS1 */
        if (hs) {
            int on = strat == VM_S_FES ? fenv > VM_SAG_SWITCH : feff >= VM_SAG_SWITCH;
            double aS = on ? tp[VM_T_AS2] : tp[VM_T_AS1];
            dy[k + 2] = (aS - S) / tp[VM_T_TS];
        } else {
            dy[k + 2] = 0.0;
        }
        /* effective length (Brown & Cheng): Leff' = (L - Leff)^3 / (TL (1 - Af)) */
        if (strat == VM_S_BC) {
            double e = L - Leff;
            double den = tp[VM_T_TL] * (om > VM_U_OFF ? om : VM_U_OFF);
            dy[k + 3] = e * e * e / den;
        } else {
            dy[k + 3] = 0.0;
        }
        if (jac) {
            double invT2 = 1.0 / (Tf * Tf);
            JJ(k, k) += -1.0 / Tf;
            JJ(k, 0) += -r1 * invT2 * tL;
            JJ(k, k + 1) += -r1 * invT2 * tfe;
            JJ(k, k + 2) += -r1 * invT2 * tS;
            JJ(k, iy) += -r1 * invT2 * tY;
            JJ(k, k + 3) += -r1 * invT2 * tLe;
            JJ(k + 1, k) += 1.0 / Tf;
            JJ(k + 1, k + 1) += -1.0 / Tf - r2 * invT2 * tfe;
            JJ(k + 1, 0) += -r2 * invT2 * tL;
            JJ(k + 1, k + 2) += -r2 * invT2 * tS;
            JJ(k + 1, iy) += -r2 * invT2 * tY;
            JJ(k + 1, k + 3) += -r2 * invT2 * tLe;
            if (hs) JJ(k + 2, k + 2) = -1.0 / tp[VM_T_TS];
            if (strat == VM_S_BC) {
                double e = L - Leff;
                double omg = om > VM_U_OFF ? om : VM_U_OFF;
                double den = tp[VM_T_TL] * omg;
                double c3 = e * e * e / (tp[VM_T_TL] * omg * omg);
                JJ(k + 3, 0) += 3.0 * e * e / den;
                JJ(k + 3, k + 3) += -3.0 * e * e / den + c3 * a_L;
                JJ(k + 3, k + 1) += c3 * a_fe;
                JJ(k + 3, k + 2) += c3 * a_S;
                JJ(k + 3, iy) += c3 * a_Y;
            }
        }
        /* CE force contributions (SPEC 4 "CE force") */
        if (strat == VM_S_BC || strat == VM_S_ND) {
            double g = fp2 + gl[ii], p = m->up[j];
            fce += g * af * p;
            fce_L += ((dfp2 + gl_L[ii]) * af + (strat == VM_S_BC ? 0.0 : g * a_L)) * p;
            fce_V += gl_V[ii] * af * p;
            if (jac) {
                dce[k + 1] += g * a_fe * p;
                dce[k + 2] += g * a_S * p;
                dce[iy] += g * a_Y * p;
                if (strat == VM_S_BC) dce[k + 3] += g * a_L * p;
            }
        } else if (strat == VM_S_NC) {
            double g = fp2 + gl[ii], c = Ueff * W[j];
            fce += c * af * g;
            fce_L += c * ((dfp2 + gl_L[ii]) * af + g * a_L);
            fce_V += c * gl_V[ii] * af;
            if (jac) {
                dce[k + 1] += c * a_fe * g;
                dce[k + 2] += c * a_S * g;
                dce[iy] += c * a_Y * g;
                dce[2] += (W[j] + Ueff * dW[j]) * af * g;
            }
        } else {
            double p = m->up[j];
            fce += feff * p * af * gl[ii];
            fce_L += feff * p * (a_L * gl[ii] + af * gl_L[ii]);
            fce_V += feff * p * af * gl_V[ii];
            fes_B += p * af * fp2;
            fes_BL += p * (a_L * fp2 + af * dfp2);
            if (jac) {
                dce[k + 1] += p * af * gl[ii];
                dce[k + 2] += feff * p * a_S * gl[ii];
                dce[iy] += feff * p * a_Y * gl[ii];
                dB[k + 2] += p * a_S * fp2;
                dB[iy] += p * a_Y * fp2;
            }
        }
    }
    if (strat == VM_S_FES && fes_B > 0.0) {
        fce += fes_B;
        fce_L += fes_BL;
        fce_V += G[VM_G_ETA];
        if (jac)
            for (r = 0; r < n; r++) dce[r] += dB[r];
    }
    /* V' = KM (Fse - Fce), Fce clipped at >= 0 */
    clipped = fce < 0.0;
    if (clipped) fce = 0.0;
    dy[1] = KM * (fse - fce);
    if (jac) {
        JJ(1, 0) = KM * dfse;
        if (!clipped) {
            JJ(1, 0) -= KM * fce_L;
            JJ(1, 1) = -KM * fce_V;
            for (r = 2; r < n; r++) JJ(1, r) = -KM * dce[r];
        }
    }
    free(buf);
    return fse;
#undef JJ
}
