"""The studies, as data: one entry per swept parameter (read by studies.py).

Every entry names
  study      the name in the CSV and the tables
  kind       'rev'    dem-pack + dem-run biaxial on one or several seeds (REV units)
             'femdem' `femdem run` on the small FEMxDEM biaxial scene (BASE_FEMDEM below)
             'fem'    `fem-run` on the Drucker-Prager softening biaxial scene (BASE_FEM below)
  parameter  what is swept: for 'rev' a REV config key (n_grains, dt_fraction, ...) or a run
             option (inertial_number, servo_periods); for 'femdem' / 'fem' a dotted scene key
             ('law.tangent', 'loading.increments', 'mesh.rectangle.nx', ...) or a list of them
             swept together (then every value is a list too)
  values     the settings, and
  reference  the setting the errors are measured against (the finest one; an analytical value
             would go here if there were one).
Optional: seeds (rev), base (overrides of the base setting for this study only), enabled
(False with a reason: the entry is listed as not run).

A new sweep is one more entry (the second-gradient modulus D is one: the scene key
regularization.D, with regularization.type set by its base).
"""

# The small FEMxDEM biaxial scene of the studies (the quick paper case, shrunk so that one run
# takes tens of seconds): 1 x 2 Q8 = 8 REVs of 60 grains, 2 % axial strain, the lower element
# weakened (p* = 0.5) so that the response is not homogeneous. QUICK_FEMDEM shrinks it further.
BASE_FEMDEM = {
    "geometry": {"width": 0.05, "height": 0.1, "nx": 1, "ny": 2},
    "rev": {"config": {"n_grains": 60, "seed": 5}},
    "sigma2": 100.0e3,
    "loading": {"axial_strain": 0.02, "increments": 8},
    "law": {
        "inertial_number": 1.0e-3,
        "tangent": "elastic",
        "relaxation": {"unbalanced_tolerance": 0, "kinetic_tolerance": 0, "max_steps": 200,
                       "per_deform_step": 0.3},
    },
    "newton": {"strategy": "full", "residual_tolerance": 2.0e-2, "max_iterations": 30},
    "imperfection": {"cells": [[0, 0]], "p_star": 0.5},
    "threads": 1,
}
QUICK_FEMDEM = {"rev.config.n_grains": 40, "loading.axial_strain": 0.01, "loading.increments": 4}

# workflows/fem-softening/biaxial_8x16.yaml with the mesh and the increments as parameters.
def _dp(cohesion):
    return {"law": "drucker_prager", "young": 500, "poisson": 0.3, "cohesion": cohesion,
            "friction": 30, "dilatancy": 5, "softening_modulus": -1, "residual_cohesion": 0.2}


BASE_FEM = {
    "mesh": {"rectangle": {"width": 0.05, "height": 0.1, "nx": 8, "ny": 16, "element": "Q8",
                           "weak_cells": [[0, 7]]}},
    "kinematics": "small",
    "materials": {"domain": _dp(0.5), "weak": _dp(0.45)},
    "solver": {"strategy": "full", "residual_tolerance": 1.0e-8, "max_iterations": 20},
    "stages": [
        {"name": "confine", "increments": 2,
         "displacements": [{"group": "bottom", "uy": 0}, {"group": "corner", "ux": 0}],
         "pressures": [{"group": g, "value": 1, "start": 0} for g in ("left", "right", "top")]},
        {"name": "compress", "duration": 1, "increments": 100,
         "displacements": [{"group": "bottom", "uy": 0}, {"group": "corner", "ux": 0},
                           {"group": "top", "uy": -0.01}],
         "pressures": [{"group": g, "value": 1} for g in ("left", "right")]},
    ],
    "output": {"every": 1000},
}

# The weak cell sits just below mid-height; keep it there when the mesh changes.
def _mesh(nx, ny):
    return [nx, ny, [[0, ny // 2 - 1]]]


# The second-gradient modulus D of the macro scale (Chambon's element, docs/second-gradient.md):
# the femdem scene key regularization: {type: second_gradient, D: value}, D in Pa m^2 (the study
# scene is in physical units, sigma2 = 100 kPa). The sweep spans the classical limit (D = 1: on
# the 0.05 m elements of the study scene D / (sigma2 h^2) ~ 4e-3, the response is the classical
# one within the REV noise) up to a modulus that stiffens the response (D = 1e3 to 1e4). The
# reference is the smallest D: the errors say how much the regularization changes the global
# response, and the times what it costs (the extra fields add unknowns to the LU and may change
# the Newton iterations). The band-width study with D is workflows/regularization (femdem target).
_SECOND_GRADIENT = {"regularization.type": "second_gradient"}

_MESH_KEYS = ["mesh.rectangle.nx", "mesh.rectangle.ny", "mesh.rectangle.weak_cells"]
_TANGENT_NEWTON = ["law.tangent", "newton.strategy"]
_COMBINATIONS = [[t, s] for t in ("elastic", "condensed", "perturbation")
                 for s in ("full", "modified", "initial")]

QUICK = [
    dict(study="inertial_number", kind="rev", parameter="inertial_number",
         values=[8e-3, 4e-3, 2e-3, 1e-3], reference=1e-3, seeds=[1, 2],
         base=dict(n_grains=100, strain=0.04)),
    dict(study="dt_fraction", kind="rev", parameter="dt_fraction",
         values=[0.4, 0.3, 0.2, 0.1], reference=0.1, seeds=[1, 2],
         base=dict(n_grains=100, strain=0.04, inertial_number=2e-3)),
    dict(study="rev_size", kind="rev", parameter="n_grains",
         values=[50, 100, 200], reference=200, seeds=[1, 2, 3],
         base=dict(strain=0.04, inertial_number=2e-3)),
    dict(study="tangent_newton", kind="femdem", parameter=_TANGENT_NEWTON,
         values=[["elastic", "full"], ["elastic", "modified"], ["elastic", "initial"],
                 ["condensed", "full"]],
         reference=["elastic", "full"], base=QUICK_FEMDEM),
    dict(study="relaxation_steps", kind="femdem", parameter="law.relaxation.per_deform_step",
         values=[0.1, 0.3, 1.0], reference=1.0, base=QUICK_FEMDEM),
    dict(study="load_increments", kind="femdem", parameter="loading.increments",
         values=[2, 4, 8], reference=8, base=QUICK_FEMDEM),
    dict(study="relaxation_tolerance", kind="femdem",
         parameter=["law.relaxation.unbalanced_tolerance", "law.relaxation.kinetic_tolerance"],
         values=[[3e-2, 1e-4], [1e-2, 1e-4], [0, 0]], reference=[0, 0],
         base=dict(QUICK_FEMDEM, **{"law.relaxation.max_steps": 600,
                                    "law.relaxation.per_deform_step": 0})),
    dict(study="mesh_size", kind="fem", parameter=_MESH_KEYS,
         values=[_mesh(2, 4), _mesh(4, 8), _mesh(8, 16)], reference=_mesh(8, 16),
         base={"stages.1.increments": 40}),
    dict(study="fem_load_increments", kind="fem", parameter="stages.1.increments",
         values=[10, 20, 40], reference=40,
         base={"mesh.rectangle.nx": 4, "mesh.rectangle.ny": 8,
               "mesh.rectangle.weak_cells": [[0, 3]]}),
    dict(study="second_gradient_D", kind="femdem", parameter="regularization.D",
         values=[1.0, 30.0, 1000.0], reference=1.0, base={**QUICK_FEMDEM, **_SECOND_GRADIENT}),
]

FULL = [
    dict(study="inertial_number", kind="rev", parameter="inertial_number",
         values=[1e-2, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4], reference=2.5e-4, seeds=[1, 2, 3, 4],
         base=dict(n_grains=400, strain=0.06)),
    dict(study="dt_fraction", kind="rev", parameter="dt_fraction",
         values=[0.4, 0.3, 0.2, 0.1, 0.05], reference=0.05, seeds=[1, 2, 3, 4],
         base=dict(n_grains=400, strain=0.06, inertial_number=1e-3)),
    dict(study="rev_size", kind="rev", parameter="n_grains",
         values=[50, 100, 200, 400, 800, 1600], reference=1600, seeds=[1, 2, 3, 4],
         base=dict(strain=0.06, inertial_number=2e-3)),
    dict(study="servo_periods", kind="rev", parameter="servo_periods",
         values=[0.4, 0.2, 0.1, 0.05], reference=0.05, seeds=[1, 2, 3, 4],
         base=dict(n_grains=400, strain=0.06, inertial_number=1e-3)),
    dict(study="tangent_newton", kind="femdem", parameter=_TANGENT_NEWTON,
         values=_COMBINATIONS, reference=["elastic", "full"]),
    dict(study="relaxation_steps", kind="femdem", parameter="law.relaxation.per_deform_step",
         values=[0.1, 0.3, 1.0, 3.0], reference=3.0, base={"law.relaxation.max_steps": 1000}),
    dict(study="relaxation_tolerance", kind="femdem",
         parameter=["law.relaxation.unbalanced_tolerance", "law.relaxation.kinetic_tolerance"],
         values=[[1e-1, 1e-3], [3e-2, 1e-4], [1e-2, 1e-4], [0, 0]], reference=[0, 0],
         base={"law.relaxation.max_steps": 1000, "law.relaxation.per_deform_step": 0}),
    dict(study="load_increments", kind="femdem", parameter="loading.increments",
         values=[4, 8, 16, 32], reference=32),
    dict(study="femdem_mesh", kind="femdem", parameter=["geometry.nx", "geometry.ny"],
         values=[[1, 2], [2, 4]], reference=[2, 4]),
    dict(study="mesh_size", kind="fem", parameter=_MESH_KEYS,
         values=[_mesh(2, 4), _mesh(4, 8), _mesh(8, 16), _mesh(16, 32)], reference=_mesh(16, 32)),
    dict(study="fem_load_increments", kind="fem", parameter="stages.1.increments",
         values=[10, 25, 50, 100, 200], reference=200),
    dict(study="second_gradient_D", kind="femdem", parameter="regularization.D",
         values=[1.0, 10.0, 100.0, 1000.0, 10000.0], reference=1.0, base=_SECOND_GRADIENT),
]
