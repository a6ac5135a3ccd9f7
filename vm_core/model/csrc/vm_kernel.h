/* Virtual Muscle simulation kernel: plain C99, no Python.
 *
 * The model equations of SPEC section 4 for the four recruitment strategies
 * (SPEC 3), the fast fixed-step scheme (staggered Strang splitting: the unit
 * filters advanced exactly over a step, L-stable SDIRK2 with Newton on the
 * stiff (L, V) pair, events located within a step), the full right-hand side
 * with its analytic Jacobian (for an adaptive stiff solver: the reference
 * mode), and a batch over many models on threads.
 *
 * Units: lengths of the musculotendon path in cm, fascicle length L in L0,
 * velocity V in L0/s, forces in F0, time in s, time constants in s.
 *
 * Memory: every object is created by a vm_*_new function and released by the
 * matching vm_*_free; nothing is global, so any number of models and
 * simulations are independent (and may run on different threads; a vm_model
 * is read-only after creation and may be shared by many vm_sim).
 * Pointers passed in are only read during the call (vm_model_new copies
 * the arrays); output buffers are caller-allocated.
 *
 * Compiles warning-free with gcc -std=c99 -Wall -Wextra -Wpedantic; kept to
 * what MSVC accepts (Windows threads under _WIN32; not compiled with MSVC here).
 */
#ifndef VM_KERNEL_H
#define VM_KERNEL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VM_KERNEL_VERSION 3   /* bumped when the state layout changes (2: plan 13, cache +nt;
                                 3: plan 14) */

/* ---- muscle constants: G[VM_NG] (vm_core.model.spec.ModelSpec.arrays) ---- */
#define VM_G_L0    0   /* optimal fascicle length, cm */
#define VM_G_L0T   1   /* tendon slack-ish length, cm */
#define VM_G_LMAX  2   /* Lmax, L0 */
#define VM_G_F0    3   /* N */
#define VM_G_MASS  4   /* g */
#define VM_G_C1    5
#define VM_G_K1    6
#define VM_G_LR1   7
#define VM_G_C2    8
#define VM_G_K2    9
#define VM_G_LR2  10
#define VM_G_CT   11
#define VM_G_KT   12
#define VM_G_LRT  13
#define VM_G_ETA  14   /* viscosity */
#define VM_G_UR   15
#define VM_G_STRAT 16  /* VM_S_* as a double */
#define VM_G_KM   17   /* F0 / (mass/2 kg) / (L0 m): V' = KM (Fse - Fce) */
#define VM_NG     18

/* ---- fiber-type coefficients: TP[nt][VM_NTP], row-major ---- */
#define VM_T_OMEGA  0
#define VM_T_BETA   1
#define VM_T_RHO    2
#define VM_T_VMAX   3
#define VM_T_CV0    4
#define VM_T_CV1    5
#define VM_T_AV0    6
#define VM_T_AV1    7
#define VM_T_AV2    8
#define VM_T_BV     9
#define VM_T_AF    10
#define VM_T_NF0   11
#define VM_T_NF1   12
#define VM_T_TL    13   /* s */
#define VM_T_TF1   14   /* s */
#define VM_T_TF2   15   /* s */
#define VM_T_TF3   16   /* s */
#define VM_T_TF4   17   /* s */
#define VM_T_AS1   18
#define VM_T_AS2   19
#define VM_T_TS    20   /* s */
#define VM_T_CY    21
#define VM_T_VY    22
#define VM_T_TY    23   /* s */
#define VM_T_FMIN  24
#define VM_T_FMAX  25
#define VM_T_F05   26
#define VM_T_P     27   /* the type's fraction of the PCSA */
#define VM_T_HASSAG   28   /* 1.0 if aS1 != aS2 */
#define VM_T_HASYIELD 29   /* 1.0 if cY != 0 */
#define VM_T_THR   30   /* unused by the kernel */
#define VM_NTP     31

/* ---- recruitment strategies (G[VM_G_STRAT]) ---- */
#define VM_S_BC   0   /* natural-discrete-bc (Brown & Cheng) */
#define VM_S_ND   1   /* natural-discrete */
#define VM_S_NC   2   /* natural-continuous */
#define VM_S_FES  3   /* intramuscular-fes */

/* ---- state vector y (double[vm_state_size]) ----
 *   y[0] L (L0)   y[1] V (L0/s)   y[2] Ueff (natural continuous; else 0)
 *   y[3 + i]                  Y of fiber type i (i < nt)
 *   y[3 + nt + 4 j + 0..3]    f_int, f_eff, S, Leff of unit j (j < nu)
 * In the fast scheme the unit entries (and Ueff) live half a step behind
 * (L, V) once a step has been taken (staggered splitting; Y is advanced
 * with (L, V) and stays synchronous); the integrator bookkeeping below says
 * where.
 *
 * ---- integrator bookkeeping of the fast scheme (double[VM_PLAN_SIZE]) ----
 *   [0] input velocity of the last interval (cm/s)  [1] refinement time left
 *   [2] last acceleration  [3] fascicle length of the Af cache
 *   [4] 1 once the unit filters are staggered and the cache is filled, else 0
 *   [5] time from the unit filters to the end of the last step
 *   [6], [7] activation and frequency at the unit filters' time
 *   [8] flight regime time left (s; the tendon was slack within VM_FLIGHT_HOLD)
 *   [9] time left at hmax / VM_IMPACT_F (s; after an impact, over a step of U)
 *   [10] the last refinement's factor hmax / step (halved each input interval
 *   after a window)
 *   [11] activation slope of the last interval (1/s)
 *   [12] the refinement window's factor hmax / step (plan[1] > 0)
 *   [13] ringing regime time left (s; VM_RING_HOLD after a step of a barely
 *   damped (L, V) block in motion)
 * All zeros = a fresh state (unit filters synchronous with L, V).
 *
 * ---- the Af cache / work array (double[vm_cache_size]) ----
 *   [0, 2nt) per-type force coefficients, [2nt, 3nt) Y at the middle of the
 *   unit interval, [3nt, 4nt) dY/dt, [4nt, 5nt) the L of the last FL
 *   evaluation, [5nt, 6nt) FL there, then 4 per unit: Af, 1 - Af, dAf/dL,
 *   dAf/dt, then 2 per fiber type: FL and dFL/dL, then Y at the end of the
 *   unit interval per fiber type, then per fiber type the last pass's dA/dL
 *   (the force coefficients' L slope, for the unit-side error estimate).
 * Restoring y, plan and cache continues a run bit for bit.
 */
#define VM_PLAN_SIZE 14

/* ---- error codes ---- */
#define VM_OK          0
#define VM_ERR_ARG    -1   /* a count or pointer is invalid */
#define VM_ERR_INDEX  -2   /* a unit's fiber-type index is out of range */
#define VM_ERR_VALUE  -3   /* a non-finite number in G, TP, UP or UTHR */
#define VM_ERR_NOMEM  -4

typedef struct vm_model vm_model;   /* opaque, read-only once created */
typedef struct vm_sim vm_sim;       /* a model's running state + work buffers */

/* Create a model from the flat arrays of ModelSpec.arrays(): G[VM_NG],
 * TP[nt * VM_NTP] (row-major), ut[nu] (fiber-type index of each unit, rank
 * order), up[nu] (unit PCSA fraction), uthr[nu] (recruitment threshold).
 * All are copied. Returns NULL on error with *err (if err) set to a VM_ERR_*
 * code; *bad (if bad) = the offending unit index for VM_ERR_INDEX. */
vm_model *vm_model_new(int nt, int nu, const double *G, const double *TP,
                       const int64_t *ut, const double *up, const double *uthr,
                       int *err, int *bad);
void vm_model_free(vm_model *m);
int vm_model_nt(const vm_model *m);
int vm_model_nu(const vm_model *m);
int vm_model_strategy(const vm_model *m);
double vm_model_f0(const vm_model *m);            /* N */

int vm_state_size(const vm_model *m);             /* 3 + nt + 4 nu */
int vm_cache_size(const vm_model *m);             /* (6 + 4) nt + 4 nu */

/* SPEC 4 pieces usable on their own */
double vm_tendon_force(const vm_model *m, double lmt_cm, double L);   /* Fse, F0 */
double vm_passive_equilibrium(const vm_model *m, double lmt_cm);      /* L, L0 */
double vm_closed_form_L(const vm_model *m, double lmt_cm);            /* L, L0 */
/* y = the initial state of SPEC 4 at musculotendon length lmt_cm: L at the
 * passive equilibrium (exact != 0) or the closed form. */
void vm_init_state(const vm_model *m, double lmt_cm, int exact, double *y);

/* Full right-hand side dy = f(y) at inputs (lmt_cm, U clipped to [0, 1]
 * by the caller, frequency fst); if J != NULL also the analytic Jacobian
 * J[r * n + c] = d dy[r] / d y[c] (n = vm_state_size, row-major, overwritten).
 * Returns Fse (F0). */
double vm_rhs(const vm_model *m, double lmt_cm, double U, double fst,
              const double *y, double *dy, double *J);

/* ---- the fast scheme on a simulation object ---- */
/* A simulation of model m (which must outlive it) with internal step <= hmax
 * (s). Owns y, plan, cache and scratch buffers. */
vm_sim *vm_sim_new(const vm_model *m, double hmax);
void vm_sim_free(vm_sim *s);
const vm_model *vm_sim_model(const vm_sim *s);
/* Start at the initial state for musculotendon length lmt_cm (see
 * vm_init_state); inputs (lmt_cm, u, f) become the "previous" inputs.
 * Returns Fse (F0). */
double vm_sim_reset(vm_sim *s, double lmt_cm, double u, double f, int exact);
/* One input interval of dt s: inputs linear from the previous values to
 * (lmt_cm, u, f) (u clipped to [0, 1] by the caller), internal steps <= hmax.
 * Returns Fse (F0) at the end. */
double vm_sim_advance(vm_sim *s, double dt, double lmt_cm, double u, double f);
/* Run over n input rows t[k], lmt[k], u[k], f[k]; the state must be at t[0]
 * with previous inputs row 0 (any value is overwritten by row 0). Writes
 * Fse (F0), L, V at each row to out_f, out_L, out_V (any may be NULL).
 * Ends at t[n-1]. */
void vm_sim_run(vm_sim *s, int n, const double *t, const double *lmt,
                const double *u, const double *f,
                double *out_f, double *out_L, double *out_V);
double vm_sim_L(const vm_sim *s);          /* fascicle length, L0 */
double vm_sim_V(const vm_sim *s);          /* fascicle velocity, L0/s */
double vm_sim_force(const vm_sim *s);      /* Fse (F0) at the previous inputs */
/* Direct access to the state (for saving/restoring): y[vm_state_size],
 * plan[VM_PLAN_SIZE], cache[vm_cache_size], last[3] = previous inputs
 * (lmt_cm, u, f). Writing them is allowed (restoring a saved state). */
double *vm_sim_y(vm_sim *s);
double *vm_sim_plan(vm_sim *s);
double *vm_sim_cache(vm_sim *s);
double *vm_sim_last(vm_sim *s);

/* ---- a batch: M independent runs over the same n time rows ----
 * sims[k] is at t[0] (as vm_sim_run); row-major inputs LG, UG, FG and
 * outputs OUT (Fse), OUTL, OUTV of shape (M, n) (outputs may be NULL).
 * threads <= 1 runs in the calling thread; more use POSIX threads (or
 * Windows threads). Returns VM_OK or VM_ERR_NOMEM (threads could not start:
 * then everything ran in the calling thread). */
int vm_batch_run(int M, vm_sim *const *sims, int n, const double *t,
                 const double *LG, const double *UG, const double *FG,
                 double *OUT, double *OUTL, double *OUTV, int threads);
/* The same with a row stride per input (in doubles: n for one row per model,
 * 0 for one row shared by all models). */
int vm_batch_run_strided(int M, vm_sim *const *sims, int n, const double *t,
                         const double *LG, size_t sL, const double *UG, size_t sU,
                         const double *FG, size_t sF, double *OUT, double *OUTL,
                         double *OUTV, int threads);

#ifdef __cplusplus
}
#endif
#endif
