"""The demo's check step: a faultless execution passes, the faulty one names its failures."""

from pathlib import Path

from robtest.demo import DEMO_FAULTS, STEPS, DemoRun, check_simulated_executions
from robtest.io import read_json
from robtest.plan import plan_from_dict

PLAN_FILE = Path(__file__).parent / "data" / "logs" / "plan-square.json"


def test_check_step_is_in_the_demo_after_the_files():
    names = [what for what, _ in STEPS]
    assert names.index("simulate executions and check them") > \
        names.index("write programs, graph and picture")


def test_check_step_shows_the_failing_moves():
    run = DemoRun(out_dir=Path("out"))
    run.plan = plan_from_dict(read_json(PLAN_FILE))
    lines = check_simulated_executions(run)
    assert lines[0].startswith("check      simulated execution: PASS, 391 samples, "
                               "max deviation 0.000 mm")
    assert DEMO_FAULTS == ("miss",)  # the middle point, p30 of five
    assert lines[1] == ("check      with fault miss: FAIL, 3 of 4 moves failed; "
                        "never reached: p30")
    assert lines[2].startswith("           move 2 (p20 -> p30): point p30 never reached")
    assert lines[-1].startswith(f"           try: robtest simulate {Path('out') / 'plan.json'}")
