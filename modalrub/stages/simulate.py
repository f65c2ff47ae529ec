"""The ``simulate`` stage: the speed sweep with blade-tip contact, out/sim/.

It integrates the modal interface of out/rom.npz, whatever its basis (the full-order
reference included: the rom stage writes every mode for ``model = "beam-full"``).
"""

from __future__ import annotations

from contact import simulation_filename
from contact.sweep import RunSettings, run_sweep
from modalrub.schema import Case
from modalrub.stages import Stage, rom
from rom import read_interface


def outputs(case: Case):
    sim = case.out / "sim"
    return [sim / simulation_filename(i) for i in range(len(case.speeds()))] + \
        [sim / "sweep.npz"]


def inputs(case: Case):
    return rom.outputs(case)


def settings(case: Case) -> RunSettings:
    """The run settings of a case (its contact, excitation, time and study keys)."""
    c, e, t, s = case.contact, case.excitation, case.time, case.study
    return RunSettings(clearance=c.clearance, friction=c.friction, method=c.method,
                       penalty_stiffness=c.penalty_stiffness, step=t.step, safety=t.safety,
                       steps_per_passage=t.steps_per_passage, revolutions=t.revolutions,
                       duration=t.duration, output_rate=t.output_rate,
                       pulse_amplitude=e.pulse_amplitude, pulse_reach=e.pulse_reach,
                       pulse_duration=e.pulse_duration,
                       divergence_amplitude=s.divergence_amplitude, model=case.model.type)


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    face = read_interface(rom.outputs(case)[0])
    sweep = run_sweep(face, settings(case), case.speeds(), directory=case.out / "sim",
                      jobs=jobs, progress=progress)
    return {"sweep": sweep.rows(), "critical_speed_numerical": sweep.critical_speed_numerical}


STAGE = Stage(name="simulate", sections=("model", "contact", "excitation", "time", "study"),
              packages=("rom", "contact"), inputs=inputs, outputs=outputs, run=run)
