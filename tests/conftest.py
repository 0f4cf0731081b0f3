import warnings

import latticeweld  # noqa: F401  (registers the envs)
import pytest

#: Every registered env id, from the core's task table.
ENV_IDS = [t.id for t in latticeweld.spec.TASKS]

#: Option sets every env id must pass the checkers with.
OPTION_SETS = {
    "default": {},
    "noise": {"noise": 1.0},
    "mismatch": {"mismatch": 0.2},
    "friction": {"wheel_friction": 0.002, "slider_friction": 5.0},
    "spread": {"init_spread": 1.0},
    "computed_torque": {"action_mode": "computed_torque"},
    "paper_period": {"control_dt": 0.01},
}


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium's own notice that CornerTurn-v0, v1 and v2 have a newer version: they stay
        # registered on purpose, so that old results reproduce.
        warnings.filterwarnings(
            "ignore", message=".*CornerTurn-v[012] is out of date.*", category=DeprecationWarning
        )
        yield
