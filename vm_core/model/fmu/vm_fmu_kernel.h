/* The six things the FMI wrapper (vm_fmi2.c) asks of the simulation kernel
 * (csrc/vm_kernel.h); vm_fmu_kernel.c implements them with the kernel's own
 * functions, the same ones the Python extension calls. */
#ifndef VM_FMU_KERNEL_H
#define VM_FMU_KERNEL_H

#include <stddef.h>
#include "vm_fmu_model.h"

typedef struct vm_fmu_kernel vm_fmu_kernel;   /* model + scratch of one instance */

/* Bytes to allocate for one instance's kernel object (0: the model data
 * does not fit this kernel; *why names the reason). */
size_t vm_fmu_kernel_size(const vm_fmu_model *md, const char **why);
/* Fill the kernel object in *mem (vm_fmu_kernel_size bytes, zeroed). */
vm_fmu_kernel *vm_fmu_kernel_init(void *mem, const vm_fmu_model *md);
/* Length (doubles) of the integrator state: everything a run continues from. */
size_t vm_fmu_state_len(const vm_fmu_kernel *k);
/* The initial state at musculotendon length lmt (cm): V = 0 at the passive
 * equilibrium, as Model.initial_state with initial="equilibrium". */
void vm_fmu_initial_state(const vm_fmu_kernel *k, double *state, double lmt);
/* One input interval of dt seconds, inputs linear from (l0, u0, f0) to
 * (l1, u1, f1) (lengths in cm, activation clipped, frequency pps), internal
 * steps <= hmax: what Model.simulate does between two rows. */
void vm_fmu_advance(vm_fmu_kernel *k, double *state, double dt, double l0, double l1,
                    double u0, double u1, double f0, double f1, double hmax);
/* Tendon force (F0) at musculotendon length lmt (cm) for the state. */
double vm_fmu_force(const vm_fmu_kernel *k, const double *state, double lmt);
/* Fascicle length (L0) and velocity (L0/s) of the state. */
double vm_fmu_fascicle_length(const double *state);
double vm_fmu_fascicle_velocity(const double *state);

#endif
