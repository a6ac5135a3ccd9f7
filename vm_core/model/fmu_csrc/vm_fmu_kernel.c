/* The FMU's access to the simulation kernel (vm_fmu_kernel.h): a vm_model
 * built from the embedded arrays and one vm_sim running it. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vm_fmu_kernel.h"
#include "vm_kernel.h"

struct vm_fmu_kernel {
    vm_model *m;
    vm_sim *s;
    int ny, nc;          /* lengths of y and of the Af cache */
};

vm_fmu_kernel *vm_fmu_kernel_new(const vm_fmu_model *md, const char **why) {
    vm_fmu_kernel *k;
    int64_t *ut;
    int i, err = 0, bad = -1;
    if (md->ng != VM_NG || md->ntp != VM_NTP) {
        *why = "the model data were written for another kernel version (array sizes differ)";
        return NULL;
    }
    if (md->n_types < 1 || md->n_units < 1) {
        *why = "the model has no fiber type or no unit";
        return NULL;
    }
    ut = (int64_t *)malloc((size_t)md->n_units * sizeof *ut);
    k = (vm_fmu_kernel *)calloc(1, sizeof *k);
    if (!ut || !k) {
        free(ut);
        free(k);
        *why = "out of memory";
        return NULL;
    }
    for (i = 0; i < md->n_units; i++) ut[i] = md->UT[i];
    k->m = vm_model_new(md->n_types, md->n_units, md->G, md->TP, ut, md->UP, md->UTHR, &err, &bad);
    free(ut);
    if (!k->m) {
        *why = err == VM_ERR_INDEX ? "a unit's fiber-type index is out of range" :
               err == VM_ERR_VALUE ? "a constant is not finite" :
               err == VM_ERR_NOMEM ? "out of memory" : "invalid counts";
        free(k);
        return NULL;
    }
    k->s = vm_sim_new(k->m, md->hmax);
    if (!k->s) {
        vm_model_free(k->m);
        free(k);
        *why = "out of memory";
        return NULL;
    }
    k->ny = vm_state_size(k->m);
    k->nc = vm_cache_size(k->m);
    return k;
}

void vm_fmu_kernel_free(vm_fmu_kernel *k) {
    if (!k) return;
    vm_sim_free(k->s);
    vm_model_free(k->m);
    free(k);
}

size_t vm_fmu_state_len(const vm_fmu_kernel *k) {
    return (size_t)k->ny + VM_PLAN_SIZE + (size_t)k->nc + 3;
}

void vm_fmu_save(const vm_fmu_kernel *k, double *buf) {
    vm_sim *s = k->s;
    memcpy(buf, vm_sim_y(s), (size_t)k->ny * sizeof(double));
    buf += k->ny;
    memcpy(buf, vm_sim_plan(s), VM_PLAN_SIZE * sizeof(double));
    buf += VM_PLAN_SIZE;
    memcpy(buf, vm_sim_cache(s), (size_t)k->nc * sizeof(double));
    buf += k->nc;
    memcpy(buf, vm_sim_last(s), 3 * sizeof(double));
}

void vm_fmu_restore(vm_fmu_kernel *k, const double *buf) {
    vm_sim *s = k->s;
    memcpy(vm_sim_y(s), buf, (size_t)k->ny * sizeof(double));
    buf += k->ny;
    memcpy(vm_sim_plan(s), buf, VM_PLAN_SIZE * sizeof(double));
    buf += VM_PLAN_SIZE;
    memcpy(vm_sim_cache(s), buf, (size_t)k->nc * sizeof(double));
    buf += k->nc;
    memcpy(vm_sim_last(s), buf, 3 * sizeof(double));
}

void vm_fmu_initial_state(vm_fmu_kernel *k, double lmt) {
    vm_sim_reset(k->s, lmt, 0.0, 0.0, 1);
}

void vm_fmu_advance(vm_fmu_kernel *k, double dt, double l0, double l1,
                    double u0, double u1, double f0, double f1) {
    double *last = vm_sim_last(k->s);
    last[0] = l0;     /* the interval starts at this communication point's inputs */
    last[1] = u0;
    last[2] = f0;
    vm_sim_advance(k->s, dt, l1, u1, f1);
}

double vm_fmu_force(const vm_fmu_kernel *k, double lmt) {
    return vm_tendon_force(k->m, lmt, vm_sim_L(k->s));
}

double vm_fmu_fascicle_length(const vm_fmu_kernel *k) { return vm_sim_L(k->s); }

double vm_fmu_fascicle_velocity(const vm_fmu_kernel *k) { return vm_sim_V(k->s); }
