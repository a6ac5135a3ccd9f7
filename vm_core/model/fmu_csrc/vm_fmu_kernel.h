/* What the FMI wrapper (vm_fmi2.c) asks of the simulation kernel
 * (csrc/vm_kernel.h); vm_fmu_kernel.c implements it with the kernel's own
 * functions, the same ones the Python extension calls. */
#ifndef VM_FMU_KERNEL_H
#define VM_FMU_KERNEL_H

#include <stddef.h>
#include "vm_fmu_model.h"

typedef struct vm_fmu_kernel vm_fmu_kernel;   /* the model and its running simulation */

/* A kernel object for the embedded model; NULL with *why set when the
 * model data do not fit this kernel (or memory ran out). */
vm_fmu_kernel *vm_fmu_kernel_new(const vm_fmu_model *md, const char **why);
void vm_fmu_kernel_free(vm_fmu_kernel *k);
/* Length (doubles) of the integrator state: everything a run continues
 * from; vm_fmu_save / vm_fmu_restore copy it out and back (bit for bit). */
size_t vm_fmu_state_len(const vm_fmu_kernel *k);
void vm_fmu_save(const vm_fmu_kernel *k, double *buf);
void vm_fmu_restore(vm_fmu_kernel *k, const double *buf);
/* The initial state at musculotendon length lmt (cm): V = 0 at the passive
 * equilibrium, as Model.initial_state with initial="equilibrium". */
void vm_fmu_initial_state(vm_fmu_kernel *k, double lmt);
/* One input interval of dt seconds, inputs linear from (l0, u0, f0) to
 * (l1, u1, f1) (lengths in cm, activation clipped, frequency pps), internal
 * steps <= hmax: what Model.simulate does between two rows. */
void vm_fmu_advance(vm_fmu_kernel *k, double dt, double l0, double l1,
                    double u0, double u1, double f0, double f1);
/* Tendon force (F0) at musculotendon length lmt (cm) for the current state. */
double vm_fmu_force(const vm_fmu_kernel *k, double lmt);
/* Fascicle length (L0) and velocity (L0/s) of the current state. */
double vm_fmu_fascicle_length(const vm_fmu_kernel *k);
double vm_fmu_fascicle_velocity(const vm_fmu_kernel *k);

#endif
