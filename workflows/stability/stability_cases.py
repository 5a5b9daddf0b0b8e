"""The stability cases, as data (read by stability.py).

kind 'rev':  dem-pack with `config` (REV config keys over the paper's defaults; n_grains 100
             unless given), then dem-run with `run` (path, strain, inertial_number, ...).
kind 'fem':  fem-run on `scene` (a dict written as JSON, or a .geo mesh made by `geo`).
kind 'femdem': femdem run on `scene`.
`expect` documents the intended outcome ('completed' or 'refused'; `expect_message`, if given, a text the
refusal must contain, e.g. what to change); the driver fails when a case
ends otherwise, so a change of behaviour is noticed. `quick: False` keeps a case out of the quick
suite (the slow ones).
"""


def _drucker_prager(softening_modulus=-1.0, poisson=0.3, residual=0.2):
    return {"law": "drucker_prager", "young": 500, "poisson": poisson, "cohesion": 0.5,
            "friction": 30, "dilatancy": 5, "softening_modulus": softening_modulus,
            "residual_cohesion": residual}


def _fem_biaxial(material, mesh, increments=40, kinematics="small", top=-0.01):
    return {
        "mesh": mesh,
        "kinematics": kinematics,
        "materials": {"domain": material},
        "solver": {"strategy": "full", "residual_tolerance": 1.0e-8, "max_iterations": 25},
        "stages": [
            {"name": "confine", "increments": 2,
             "displacements": [{"group": "bottom", "uy": 0}, {"group": "corner", "ux": 0}],
             "pressures": [{"group": g, "value": 1, "start": 0} for g in ("left", "right", "top")]},
            {"name": "compress", "duration": 1, "increments": increments,
             "displacements": [{"group": "bottom", "uy": 0}, {"group": "corner", "ux": 0},
                               {"group": "top", "uy": top}],
             "pressures": [{"group": g, "value": 1} for g in ("left", "right")]},
        ],
        "output": {"every": 1000},
    }


def _rect(nx=4, ny=8, element="Q8"):
    return {"rectangle": {"width": 0.05, "height": 0.1, "nx": nx, "ny": ny, "element": element}}


# A transfinite quadrilateral mesh of a distorted four-sided domain: the top-right corner is
# pulled in by `pull` (fraction of the width) and the interior lines follow, so the elements are
# skewed and tapered. Groups as in the rectangle meshes.
def distorted_geo(pull, n=4):
    w, h = 0.05, 0.1
    return f"""// distorted quadrilateral, top-right corner pulled in by {pull}
Point(1) = {{0, 0, 0}};
Point(2) = {{{w}, 0, 0}};
Point(3) = {{{w * (1 - pull)}, {h * (1 - pull)}, 0}};
Point(4) = {{0, {h}, 0}};
Line(1) = {{1, 2}};
Line(2) = {{2, 3}};
Line(3) = {{3, 4}};
Line(4) = {{4, 1}};
Curve Loop(1) = {{1, 2, 3, 4}};
Plane Surface(1) = {{1}};
Transfinite Curve{{1, 3}} = {n + 1};
Transfinite Curve{{2, 4}} = {2 * n + 1};
Transfinite Surface{{1}};
Recombine Surface{{1}};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
Physical Curve("bottom") = {{1}};
Physical Curve("right") = {{2}};
Physical Curve("top") = {{3}};
Physical Curve("left") = {{4}};
Physical Point("corner") = {{1}};
Physical Surface("domain") = {{1}};
"""


BIAXIAL = {"path": "biaxial", "strain": 0.05, "inertial_number": 1e-3}

CASES = [
    # Contact stiffness: the time step follows kn automatically (dt ~ 1/sqrt(kappa)).
    dict(case="kappa_1e2", kind="rev", config={"kappa": 1e2}, run=BIAXIAL, expect="completed"),
    dict(case="kappa_1e3", kind="rev", config={"kappa": 1e3}, run=BIAXIAL, expect="completed"),
    dict(case="kappa_1e4", kind="rev", config={"kappa": 1e4}, run=dict(BIAXIAL, strain=0.02),
         expect="completed"),
    # kappa = 1e5: the preparation of 100 grains takes 3.5 M steps (30 s); the quick suite uses 40.
    dict(case="kappa_1e5", kind="rev", config={"kappa": 1e5, "n_grains": 40},
         run=dict(BIAXIAL, strain=0.005), expect="completed"),
    dict(case="kappa_1e5_100_grains", kind="rev", config={"kappa": 1e5},
         run=dict(BIAXIAL, strain=0.01), expect="completed", quick=False),
    # Cohesion and friction.
    dict(case="p_star_0", kind="rev", config={"p_star": 0}, run=BIAXIAL, expect="completed"),
    dict(case="p_star_1", kind="rev", config={"p_star": 1}, run=BIAXIAL, expect="completed"),
    dict(case="p_star_10", kind="rev", config={"p_star": 10}, run=BIAXIAL, expect="completed"),
    dict(case="mu_0", kind="rev", config={"mu": 0}, run=BIAXIAL, expect="completed"),
    dict(case="mu_0.5", kind="rev", config={"mu": 0.5}, run=BIAXIAL, expect="completed"),
    dict(case="mu_10", kind="rev", config={"mu": 10}, run=BIAXIAL, expect="completed"),
    # REV size.
    dict(case="grains_10", kind="rev", config={"n_grains": 10}, run=BIAXIAL, expect="refused"),
    dict(case="grains_20", kind="rev", config={"n_grains": 20}, run=BIAXIAL, expect="completed"),
    dict(case="grains_2000", kind="rev", config={"n_grains": 2000},
         run=dict(BIAXIAL, strain=0.01, inertial_number=1e-3), expect="completed", quick=False),
    # Too fast for its size: the lateral stress lags (I x cell size / a = 0.18); dem-run warns.
    dict(case="grains_2000_fast", kind="rev", config={"n_grains": 2000},
         run=dict(BIAXIAL, strain=0.005, inertial_number=4e-3), expect="completed", quick=False),
    # Nearly and exactly monodisperse packings (crystallize: few contacts, many rattlers).
    dict(case="monodisperse_0.95", kind="rev", config={"d_min_over_d_max": 0.95}, run=BIAXIAL,
         expect="completed"),
    dict(case="monodisperse_1", kind="rev", config={"d_min_over_d_max": 1.0}, run=BIAXIAL,
         expect="completed"),
    # Large strains and large cell distortion.
    dict(case="biaxial_30pct", kind="rev", config={},
         run=dict(BIAXIAL, strain=0.3, inertial_number=1e-2), expect="completed"),
    dict(case="shear_gamma_2", kind="rev", config={},
         run={"path": "shear", "strain": 2.0, "inertial_number": 2e-2}, expect="completed"),
    dict(case="isotropic_compression_30pct", kind="rev", config={},
         run={"path": "isotropic", "strain": 0.3, "inertial_number": 1e-2}, expect="refused"),
    # Fast loading.
    dict(case="inertial_0.01", kind="rev", config={}, run=dict(BIAXIAL, inertial_number=1e-2),
         expect="completed"),
    dict(case="inertial_0.1", kind="rev", config={}, run=dict(BIAXIAL, inertial_number=0.1),
         expect="completed"),
    dict(case="inertial_0.5", kind="rev", config={}, run=dict(BIAXIAL, inertial_number=0.5),
         expect="refused"),
    # Very small confining pressure: with the contact stiffness and the cement strength fixed,
    # sigma2 / 100 is kappa x 100 and p* x 100 in REV units.
    dict(case="confinement_0.01", kind="rev", config={"kappa": 1e5, "p_star": 100, "n_grains": 40},
         run=dict(BIAXIAL, strain=0.005), expect="completed"),
    dict(case="confinement_0.01_100_grains", kind="rev", config={"kappa": 1e5, "p_star": 100},
         run=dict(BIAXIAL, strain=0.01), expect="completed", quick=False),
    # Macro laws (fem-run).
    dict(case="fem_softening_H-1", kind="fem", scene=_fem_biaxial(_drucker_prager(-1.0), _rect()),
         expect="completed"),
    dict(case="fem_softening_H-20", kind="fem",
         scene=_fem_biaxial(_drucker_prager(-20.0, residual=0.0), _rect()), expect="completed"),
    dict(case="fem_softening_H-20_large", kind="fem",
         scene=_fem_biaxial(_drucker_prager(-20.0, residual=0.0), _rect(), kinematics="large"),
         expect="completed"),
    dict(case="fem_incompressible_nu0.4999_Q8", kind="fem",
         scene=_fem_biaxial({"law": "neo_hookean", "young": 500, "poisson": 0.4999}, _rect(),
                            increments=10, kinematics="large", top=-0.02), expect="completed"),
    dict(case="fem_incompressible_nu0.4999_Q4", kind="fem",
         scene=_fem_biaxial({"law": "neo_hookean", "young": 500, "poisson": 0.4999},
                            _rect(element="Q4"), increments=10, kinematics="large", top=-0.02),
         expect="completed"),
    # libfem stops here (Newton stalls near the end of the stage, just above the tolerance: locking);
    # the message says what to change (docs/stability.md).
    dict(case="fem_incompressible_dp_nu0.49", kind="fem",
         scene=_fem_biaxial(_drucker_prager(-1.0, poisson=0.49), _rect()), expect="refused",
         expect_message="what to change: The residual stalls just above the tolerance"),
    # Distorted elements: a transfinite Q8 mesh of a four-sided domain whose top-right corner is
    # pulled in. Elastic: fine up to a barely convex domain. Drucker-Prager on the same meshes
    # fails at the first compression increment (its return mapping, at the slanted corner;
    # the message names it and what to change). A non-convex
    # domain gives inverted elements: refused before the run.
    dict(case="fem_distorted_0.3_elastic", kind="fem", geo=distorted_geo(0.3),
         scene=_fem_biaxial({"law": "linear_elastic", "young": 500, "poisson": 0.3}, None),
         expect="completed"),
    dict(case="fem_distorted_0.45_elastic", kind="fem", geo=distorted_geo(0.45),
         scene=_fem_biaxial({"law": "linear_elastic", "young": 500, "poisson": 0.3}, None),
         expect="completed"),
    dict(case="fem_distorted_0.3_drucker_prager", kind="fem", geo=distorted_geo(0.3),
         scene=_fem_biaxial(_drucker_prager(-1.0), None), expect="refused",
         expect_message="what to change: The plasticity return mapping failed"),
    dict(case="fem_distorted_0.6_inverted", kind="fem", geo=distorted_geo(0.6),
         scene=_fem_biaxial({"law": "linear_elastic", "young": 500, "poisson": 0.3}, None),
         expect="refused"),
    # FEMxDEM: an REV too small for its periodic cell is refused by libdem; a 20-grain REV is
    # accepted, but Newton cannot follow its noisy response past 0.8 % (libcouple's message).
    dict(case="femdem_rev_10_grains", kind="femdem",
         scene={"geometry": {"width": 0.05, "height": 0.1, "nx": 1, "ny": 1},
                "rev": {"config": {"n_grains": 10, "seed": 1}},
                "loading": {"axial_strain": 0.01, "increments": 2}, "threads": 1},
         expect="refused"),
    dict(case="femdem_rev_20_grains", kind="femdem",
         scene={"geometry": {"width": 0.05, "height": 0.1, "nx": 1, "ny": 1},
                "rev": {"config": {"n_grains": 20, "seed": 1}},
                "loading": {"axial_strain": 0.01, "increments": 2}, "threads": 1},
         expect="refused"),
]
