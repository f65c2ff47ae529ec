"""The ``simulate`` stage: the speed sweep with blade-tip contact, out/sim/.

For model = "beam" or "fem" it integrates the ROM of out/rom.npz; for "beam-full" the
full-order reference: the complete eigenbasis of the beam matrices in out/modes/*.npz (read
through ``rom``), with the ROM's pulse and output coordinates.
"""

from __future__ import annotations

from contact import simulation_filename
from contact.sweep import RunSettings, run_sweep
from modalrub.schema import Case
from modalrub.stages import Stage, modes, rom
from rom import full_interface, read_interface, read_modes


def outputs(case: Case):
    sim = case.out / "sim"
    return [sim / simulation_filename(i) for i in range(len(case.speeds()))] + \
        [sim / "sweep.npz"]


def inputs(case: Case):
    return rom.outputs(case) + (modes.outputs(case) if case.model.type == "beam-full" else [])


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
    extra = {}
    if case.model.type == "beam-full":
        disk_path, casing_path = modes.outputs(case)
        full = full_interface(read_modes(disk_path), read_modes(casing_path))
        extra = {"pulse": full.pulse, "to_pair": full.to_pair, "rom_face": face}
        face = full.interface
    sweep = run_sweep(face, settings(case), case.speeds(), directory=case.out / "sim",
                      jobs=jobs, progress=progress, **extra)
    return {"sweep": sweep.rows(), "critical_speed_numerical": sweep.critical_speed_numerical}


STAGE = Stage(name="simulate", sections=("model", "contact", "excitation", "time", "study"),
              packages=("rom", "contact"), inputs=inputs, outputs=outputs, run=run)
