"""Issue 22: the box model works as a forward model of the demonstrated primitives.

REPS scores every DMP on open-loop rollouts of the STARHMM (the paper's Section III-B). With the
STARHMM's generic ridge (``reg_dynamics = 1e-3``) the phase "both hands on the box" diverged
(spectral radius 1.62) and the demonstrated 3->4 primitive's own actions ended thousands of
spreads away from the demonstration in the model, so REPS learned the 3->4 closure on noise.
``MODEL_REG_DYNAMICS`` is the ridge of ``GRID`` with the smallest open-loop error
(``baselines.experiments.boxlift_model``, ``results/boxlift_model``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from baselines.box_model import MODEL_REG_DYNAMICS, fit_box_model
from baselines.experiments.boxlift_fig4 import KINDS, base_library, geometry
from baselines.experiments.boxlift_phases import demonstrations
from baselines.library import TRANSITIONS, DMPLibrary

#: Open-loop RMS error (units of each state column's spread) the model may leave on a
#: demonstrated segment: the approaches are reproduced to a few hundredths; 3->4 (squeeze and
#: lift with the phase held at 3, as the MAP variant rolls it) to within twice the spread.
BOUND = {(1, 2): 0.1, (1, 5): 0.1, (2, 3): 0.1, (5, 3): 0.1, (3, 4): 2.0}


@pytest.mark.slow
def test_the_box_model_reproduces_every_demonstrated_primitive_open_loop():
    errors = base_library().rollout_error()
    assert set(errors) == set(TRANSITIONS)
    for t, errs in errors.items():
        assert errs and max(errs) < BOUND[t], (t, errs)


@pytest.mark.slow
def test_the_generic_ridge_diverges_on_the_demonstrated_lift():
    """The defect, so that the bound above is one the old model fails (the model as it was:
    the generic ridge toward 0, ``dynamics_prior="zero"``)."""
    d = demonstrations(1, hold_time=3.0)
    demos = d["right-first"] + d["left-first"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model, feats = fit_box_model([x.observations for x in demos], [x.actions for x in demos],
                                     n_phases=5, seed=0, reg_dynamics=1e-3,
                                     dynamics_prior="zero")  # fmt: skip
    errors = DMPLibrary(model, feats, demos, KINDS, geometry("box"), seed=0).rollout_error()
    assert min(errors[(3, 4)]) > 50 * BOUND[(3, 4)]  # thousands of spreads (results/boxlift_model)
    assert max(max(errors[t]) for t in TRANSITIONS if t != (3, 4)) < BOUND[(1, 2)]
    n = model.delta_.shape[0]
    radius = max(np.abs(np.linalg.eigvals(np.diag(model.delta_) + model.W_[k][:, :n])).max()
                 for k in range(model.n_phases_))  # fmt: skip
    assert radius > 1.5


@pytest.mark.slow
def test_the_shipped_ridge_is_the_selections():
    from baselines.experiments.boxlift_model import ridge_table, select_ridge

    table = ridge_table(grid=(1.0, MODEL_REG_DYNAMICS, 10.0))
    assert select_ridge(table) == MODEL_REG_DYNAMICS
    assert table.frame_accuracy.min() > 0.95  # the phases the model finds stay the paper's
