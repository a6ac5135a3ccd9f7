/* The muscle an FMU carries: a constant description written by the export
 * (vm_core/model/fmu.py) into model_data.c, so that the FMU needs neither the
 * databases nor Python.  The arrays are those of ModelSpec.arrays(). */
#ifndef VM_FMU_MODEL_H
#define VM_FMU_MODEL_H

/* additional outputs (bit mask of vm_fmu_model.outputs) */
#define VM_OUT_ACTIVATION 1
#define VM_OUT_FORCE_F0 2
#define VM_OUT_FASCICLE_LENGTH 4
#define VM_OUT_FASCICLE_VELOCITY 8

typedef struct {
    const char *name;        /* the muscle's name */
    const char *identifier;  /* modelIdentifier (SPEC 8) */
    const char *guid;        /* UUID derived from the embedded model */
    int strategy;            /* 0 natural-discrete-bc, 1 natural-discrete,
                                2 natural-continuous, 3 intramuscular-fes */
    int outputs;             /* VM_OUT_* bits: the database's additional outputs */
    int n_types;             /* fiber types taking part */
    int n_units;             /* motor units (one per type for the lumped strategies) */
    int ng, ntp;             /* lengths of G and of a TP row as exported */
    const double *G;         /* muscle constants, ng values */
    const double *TP;        /* fiber-type constants, n_types x ntp, row-major */
    const int *UT;           /* fiber type of each unit */
    const double *UP;        /* PCSA of each unit (fraction of the muscle) */
    const double *UTHR;      /* recruitment threshold of each unit */
    double hmax;             /* internal step limit, s (1 ms) */
    /* calculatedParameter variables, database units */
    double mass;             /* g */
    double L0, L0T, Lpath;   /* cm */
    double F0;               /* N */
    double Lmax;             /* L0 */
} vm_fmu_model;

extern const vm_fmu_model vm_fmu_model_data;

#endif
