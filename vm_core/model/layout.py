"""Index constants of the simulator's flat arrays (``ModelSpec.arrays()``),
the same numbers as ``csrc/vm_kernel.h`` (VM_G_*, VM_T_*, VM_S_*).

G  (float64[NG])        muscle-level constants, indices ``G_*``
TP (float64[nt, NTP])   fiber-type coefficients (time constants in seconds)
UT (int64[nu])          fiber-type index of each unit (rank order)
UP (float64[nu])        unit PCSA (fraction of the whole muscle; P_i for lumped)
UTHR (float64[nu])      unit recruitment threshold
"""
# --- G indices -------------------------------------------------------------
G_L0 = 0
G_L0T = 1
G_LMAX = 2
G_F0 = 3
G_MASS = 4
G_C1 = 5
G_K1 = 6
G_LR1 = 7
G_C2 = 8
G_K2 = 9
G_LR2 = 10
G_CT = 11
G_KT = 12
G_LRT = 13
G_ETA = 14
G_UR = 15
G_STRAT = 16
G_KM = 17
NG = 18

# --- TP columns --------------------------------------------------------------
T_OMEGA = 0
T_BETA = 1
T_RHO = 2
T_VMAX = 3
T_CV0 = 4
T_CV1 = 5
T_AV0 = 6
T_AV1 = 7
T_AV2 = 8
T_BV = 9
T_AF = 10
T_NF0 = 11
T_NF1 = 12
T_TL = 13
T_TF1 = 14
T_TF2 = 15
T_TF3 = 16
T_TF4 = 17
T_AS1 = 18
T_AS2 = 19
T_TS = 20
T_CY = 21
T_VY = 22
T_TY = 23
T_FMIN = 24
T_FMAX = 25
T_F05 = 26
T_P = 27
T_HASSAG = 28
T_HASYIELD = 29
T_THR = 30
NTP = 31

S_BC = 0   # natural-discrete-bc
S_ND = 1   # natural-discrete
S_NC = 2   # natural-continuous
S_FES = 3  # intramuscular-fes

PLAN_SIZE = 14   # the fast scheme's bookkeeping (vm_kernel.h)
