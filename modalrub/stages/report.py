"""The ``report`` stage: plots, mode shapes and out/report/index.html.

Reads the modes files (frequencies, the retained pairs and their plot data) and the simulate
stage's outputs (the sweep and the time histories); writes one self-contained page,
out/report/index.html, with every image embedded, and each image beside it as a file,
out/report/fig-<key>.png (the mode shapes' animations .gif) and, for every plot, the same
figure as fig-<key>.svg; the page links them. Files of figures the report no longer draws
are removed. ``out/summary.json`` is the driver's and is rewritten after the run, so the
report reads the stage files themselves, not the summary.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from modalrub.schema import SECTIONS, Case, format_value
from modalrub.stages import Stage, modes, simulate
from rom import StructureModes, atomic_path, critical_speed, read_modes
from rom.coincidence import KINDS
from rom.files import DamagedFileError


def outputs(case: Case):
    return [case.out / "report" / "index.html"]


def _parameters(case: Case):
    from post import Parameter

    # [calibration] is a record no stage reads (its changes rerun nothing)
    skip = {"fem", "calibration"} if case.model.type != "fem" else {"beam", "calibration"}
    rows = []
    for name in SECTIONS:
        if name in skip:
            continue
        section = getattr(case, name)
        for f in dataclasses.fields(section):
            rows.append(Parameter(section=name, name=f.name,
                                  value=format_value(getattr(section, f.name)),
                                  unit=f.metadata["unit"], doc=f.metadata["doc"]))
    return rows


def _frequency_results(case: Case, disk: StructureModes, casing: StructureModes) -> dict:
    k = case.model.nodal_diameter
    omega_c, omega_bd = casing.frequency(k), disk.frequency(k)
    return {
        "model": case.model.type,
        "nodal_diameter": k,
        "n_blades": case.disk.n_blades,
        "omega_c": omega_c,
        "omega_bd": omega_bd,
        # docs/model.md 1, as the modes stage reports it
        "critical_speed_analytic": critical_speed(omega_c, omega_bd, k),
        "critical_speed_numerical": None,
        "frequencies": {m.name: {str(int(kk)): float(w)
                                 for kk, w in zip(m.ks, m.frequencies, strict=True)}
                        for m in (casing, disk)},
    }


def _load_simulation(case: Case, critical_speed_analytic: float):
    """(sweep or None, [(SimulationResult, tag, why)] to plot, notes): what the simulate
    stage left.

    The runs plotted are up to ``outputs.histories`` speeds chosen by
    :func:`post.history_speeds`: the onset, the worst, the one nearest the analytic critical
    speed, then others; ``tag`` and ``why`` say which.
    """
    from contact import read_sweep
    from post import history_speeds

    path = next(p for p in simulate.outputs(case) if p.name == "sweep.npz")
    where = path.relative_to(case.directory)
    if not path.is_file():
        return None, [], [f"{where} is missing: the simulate stage has not run for this case."]
    try:
        sweep = read_sweep(case.out)
    except DamagedFileError as err:
        return None, [], [f"{where} could not be read ({err})."]
    if not len(sweep):
        return None, [], [f"{where} holds no speeds."]
    notes, runs = [], []
    for i, tag, why in history_speeds(sweep, case.outputs.histories,
                                      critical_speed=critical_speed_analytic):
        try:
            runs.append((sweep.simulation(i), tag, why))
        except DamagedFileError as err:
            notes.append(f"time history at {sweep.omega[i]:.2f} rad/s not shown: {err}")
    return sweep, runs, notes


def _load_map(case: Case):
    """(the study stage's fragment or None, notes): the map of a case with a study grid."""
    import json

    if not case.study.grid:
        return None, []
    from modalrub.stages import study

    path = study.outputs(case)[0]
    where = path.relative_to(case.directory)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if not data.get("map"):
            return None, [f"{where} holds no runs."]
        return data, []
    except FileNotFoundError:
        return None, [f"{where} is missing: the study stage has not run for this case."]
    except (OSError, UnicodeDecodeError, ValueError, AttributeError) as err:
        return None, [f"{where} could not be read ({err})."]


def _map_image(case: Case, study_map: dict):
    import post
    from post.plots import figure_svg

    info = study_map["study"]
    keys = info["keys"]
    how = (f"adaptive: the {info['coarse_speeds']} speeds of [study] refined where the motion "
           f"changes between neighbours, to {info['refine_tolerance']:g} "
           + {"critical": "Ωct"}.get(info["speed_unit"], info["speed_unit"])
           if info["adaptive"] else "every speed of [study]")
    caption = (f"Motion at each run of the study over {', '.join(keys)} ({how}): "
               f"{info['runs']} runs, against {info['equivalent_runs']} for the full grid of "
               "the same resolution. Each cell spans halfway to its neighbours, hatched where "
               "the verdict lies near a classification threshold; dots are the runs; the "
               "dashed line is the analytic critical speed Ωct = (ωc + ωbd)/k of each "
               "value" + ("" if len(keys) == 1 else
                          f" (one panel per value of {', '.join(keys[1:])})") + ".")
    figure = post.plot_study_map(study_map["map"], keys)
    return post.ReportImage(group="Study", key="map", title=f"Map over {', '.join(keys)}",
                            caption=caption, data=post.figure_png(figure),
                            svg=figure_svg(figure))


def _image_count(case: Case, sweep, histories) -> int:
    o = case.outputs
    return 4 + (sweep is not None) + _has_stress(sweep) + _has_energy(sweep) + \
        2 * o.mode_shapes + \
        2 * o.animations + 5 * len(histories)


def _has_energy(sweep) -> bool:
    return sweep is not None and bool(np.isfinite(sweep.tail_energy_nd).any())


def _coincidences(sweep, speed_range) -> list:
    """The structures' coincidences over the diagrams' speeds, from the frequencies of the
    model the sweep integrated (none without a sweep that recorded them)."""
    if sweep is None or "group_frequencies" not in sweep.info:
        return []
    from rom.coincidence import in_range
    freq, n = sweep.info["group_frequencies"], int(sweep.info["n_blades"])
    # the paper's kind over the diagrams, every kind around the swept speeds only
    wide = in_range(freq, n, speed_range, margin=0.0, kinds=KINDS[:1])
    near = in_range(freq, n, sweep.omega.tolist(), kinds=KINDS[1:])
    return sorted(wide + near, key=lambda c: c.speed)


def _has_stress(sweep) -> bool:
    return sweep is not None and bool(np.isfinite(sweep.max_stress_casing).any())



def _images(case: Case, disk, casing, results, sweep, histories, tick=lambda: None):
    """Every figure of the report, in order; ``tick()`` is called after each one."""
    import post
    from post.plots import figure_svg

    k = results["nodal_diameter"]
    ct = results["critical_speed_analytic"]
    num = results["critical_speed_numerical"]
    out = []

    def add(image):
        out.append(image)
        tick()

    def fig(group, key, title, caption, figure):
        add(post.ReportImage(group=group, key=key, title=title, caption=caption,
                             data=post.figure_png(figure), svg=figure_svg(figure)))

    fig("Diagrams", "nodal-diameter", "Nodal-diameter diagram",
        "Lowest natural frequency of each nodal diameter k for the casing and the bladed disk "
        f"({results['model']} model); the retained pair is k = {k}.",
        post.plot_nodal_diameter_diagram(casing_ks=casing.ks,
                                         casing_frequencies=casing.frequencies,
                                         disk_ks=disk.ks, disk_frequencies=disk.frequencies,
                                         k=k, n_blades=case.disk.n_blades))
    if sweep is not None:
        swept = (float(sweep.omega.min()), float(sweep.omega.max()))
    else:  # the case's speeds (fractions of Omega_ct scaled by the modes' Omega_ct)
        planned = case.speeds(ct)
        swept = (min(planned), max(planned))
    hi = swept[1]
    speed_range = (0.0, max(1.25 * hi, 1.25 * ct))
    found = _coincidences(sweep, speed_range)
    fig("Diagrams", "campbell", "Campbell diagram",
        "Frequencies of the k-nodal-diameter waves against the rotation speed Ω (counter-"
        "clockwise positive; forward: in the rotation's direction), in the fixed frame (left: "
        "the casing at ωc, the disk's forward wave at ωbd + kΩ and backward wave at "
        "|kΩ − ωbd|) and in the disk's rotating frame (right: the disk at ωbd, the casing's "
        "waves at ωc + kΩ and |ωc − kΩ|). The disk's backward wave meets the casing's "
        f"forward wave at Ωct = {ct:.2f} rad/s (circle) in both frames; lighter lines are the "
        "neighbouring nodal diameters with their own crossings, grey lines the engine orders "
        "nΩ (numbered), the shaded band the swept speeds"
        + ("; crosses: the structures' other coincidences (higher families, diameters "
           "aliased by the blade tips, both wave directions; rom.coincidence), at the "
           "casing's frequency (left) and the disk family's (right)" if found else "")
        + ". No centrifugal stiffening.",
        post.plot_campbell(casing_ks=casing.ks, casing_frequencies=casing.frequencies,
                           disk_ks=disk.ks, disk_frequencies=disk.frequencies, k=k,
                           n_blades=case.disk.n_blades, speed_range=speed_range,
                           sweep_range=swept, critical_speed_numerical=num,
                           coincidences=found))
    families = disk.families if disk.families is not None else disk.frequencies
    count = 1 if disk.families is None else disk.families.shape[1]
    fig("Diagrams", "zzenf", "ZZENF (SAFE) diagram",
        "Frequency in the disk's rotating frame against nodal diameter (0 to N/2): "
        + (f"the disk's {count} lowest mode families" if count > 1 else
           f"the disk's lowest family (the {results['model']} model's modes file holds no "
           "further families)")
        + f"; the engine orders hΩ at Ω = Ωct = {ct:.2f} rad/s zig-zag across the nodal "
        "diameters (harmonic h excites nodal diameter min(h mod N, N − h mod N)), a crossing "
        "with a family being a resonance with a static casing distortion; diamonds: the "
        "casing's forward waves as the rotating disk sees them, |ωc(h) − hΩ| (filled: "
        f"travelling backward in the disk's frame). At Ωct the casing's k = {k} wave lands "
        "on the disk's lowest family (circle).",
        post.plot_zzenf(disk_ks=disk.ks, disk_families=families,
                        n_blades=case.disk.n_blades, speed=ct, casing_ks=casing.ks,
                        casing_frequencies=casing.frequencies, k=k,
                        speed_label=r"$\Omega_{ct}$"))
    fig("Diagrams", "interaction", "Interaction diagram",
        "Wave speeds in the fixed frame against the rotation speed: the casing's waves "
        "±ωc/k and the disk's Ω ± ωbd/k. The casing's forward wave meets "
        f"the disk's counter-rotating wave at Ωct = {ct:.2f} rad/s (circle); dots are the "
        "swept speeds coloured by the simulated motion"
        + ("; diamonds: the other coincidences (ωc + ωd)/h of the casing/disk nodal "
           "diameters that the blade tips couple (h, fold(h, N)), at the casing wave's speed "
           "ωc(h)/h (which the disk's counter-rotating wave shares only where h = fold(h, N))"
           if found else "") + ".",
        post.plot_interaction_diagram(omega_c=results["omega_c"], omega_bd=results["omega_bd"],
                                      k=k, sweep=sweep, critical_speed_numerical=num,
                                      speed_range=speed_range, coincidences=found))
    if sweep is not None:
        fig("Diagrams", "sweep", "Sweep summary",
            "Largest radial displacement of the casing and of the disk at each swept speed, "
            "coloured by motion class, against the divergence threshold "
            f"({1e3 * case.study.divergence_amplitude:g} mm) at which a run is stopped; "
            "dotted lines: the coincidences (ωc + ωd)/h of the casing/disk nodal diameters "
            "marked; each interacting zone is labelled with the group holding most of its "
            "tail's modal energy.",
            post.plot_sweep(sweep, critical_speed_analytic=ct, critical_speed_numerical=num,
                            divergence_amplitude=case.study.divergence_amplitude,
                            coincidences=[c for c in found if c.kind == KINDS[0]]))
        if _has_energy(sweep):
            fig("Diagrams", "energy", "Modal energy by nodal diameter",
                "Mean modal energy over each run's tail (the part its class is judged on): "
                "the total (top, J, coloured by motion) and each nodal diameter's share of it, "
                "casing and disk (the disk's diameters in its rotating frame); one stacked bar "
                "per speed, diameters under 3% everywhere as 'other'. Dash-dot lines: the "
                "coincidences (ωc + ωd)/h labelled casing/disk nodal diameter; dotted: the "
                "other kinds and families (rom.coincidence). The retained k frames the "
                "verdict; these bars say which waves carry the motion.",
                post.plot_energy_by_diameter(sweep, coincidences=found))
    if _has_stress(sweep):
        beam = case.model.type != "fem"
        fig("Diagrams", "stress", "The linear range: peak stress and rotation",
            "Largest von Mises stress of each run ("
            + ("the axial fibre stress E (eps ± c kappa) of the beam elements: the casing at "
               "its ring nodes, the blades at their roots" if beam else
               "plane stress at the boundary vertices: the casing's faces, the blades from "
               "one element above the root") + ") and largest rotation of the material ("
            + ("the sections'" if beam else "the infinitesimal rotation") + "), over the run "
            "and over its tail, coloured by motion class, against each structure's yield "
            "strength and the small-rotation limit ([limits]). Above them the structure "
            "would have yielded, or its kinematics stopped being linear: the linear model "
            "does not describe the run.",
            post.plot_stress(sweep, yields=case.limits.yields,
                             max_rotation=case.limits.max_rotation))
    if case.outputs.mode_shapes:
        magnify = 0.12  # largest displacement drawn, as a fraction of the outer radius
        for m in (disk, casing):
            png = _rendered(case, m, f"pair-{magnify!r}",
                            lambda m=m: _png(post.render_pair(m, amplification=magnify)))
            add(post.ReportImage(
                group="Mode shapes", key=f"shape-{m.name}",
                title=f"{'Bladed disk' if m.name == 'disk' else 'Casing'}, k = {m.k} pair",
                caption="Deformed shape of each mode of the retained pair (colour: "
                        "displacement magnitude over its maximum) over the undeformed outline "
                        "(grey); thin lines are the k nodal diameters. The displacement is "
                        f"magnified to {magnify:.0%} of the outer radius.",
                data=png))
    if case.outputs.animations:
        for m in (disk, casing):
            add(post.ReportImage(
                group="Mode shapes", key=f"wave-{m.name}", kind="gif",
                title=f"{'Bladed disk' if m.name == 'disk' else 'Casing'} travelling wave",
                caption="Mode 1 cos(ωt) + mode 2 sin(ωt) over one period "
                        f"({2 * np.pi / m.omega[0] * 1e3:.2f} ms); the pattern turns by "
                        "one wavelength, 2π/k.",
                data=_rendered(case, m, "wave", lambda m=m: post.render_travelling_wave(m))))
    for h, tag, _why in histories:
        omega = h.omega
        group = _history_group(h, tag)
        label = f"{omega:.2f} rad/s" + (f", {h.motion.replace('_', ' ')}" if h.motion else "")
        fig(group, f"q-{omega:.2f}", f"Modal coordinates, {label}",
            "The envelopes of the four modal coordinates, casing q_c1, q_c2 and bladed disk "
            "q_b1, q_b2 (disk in the rotating frame; mass-normalised, kg^1/2 m): the largest "
            "|q| of each revolution, on a logarithmic scale, so that an exponential growth or "
            "decay is a straight line and a sustained motion a level one. Their frequencies "
            "are the spectrograms'.", post.plot_modal_coordinates(h))
        fig(group, f"gaps-{omega:.2f}", f"Blade-tip gaps, {label}",
            "Gap of every blade (1 to N) against time: black is contact (gap 0), warm an open "
            "gap, blue would be a penetration. Top: the whole run, each column the smallest gap "
            "of its time window; middle: the detail at full resolution; bottom: the gap of the "
            "blade most often in contact over the detail, with the clearance at rest. Stripes "
            "slanting across the blades are a travelling pattern.",
            post.plot_gap_heatmap(h, clearance=case.contact.clearance))
        fig(group, f"spectrogram-{omega:.2f}", f"Spectrograms, {label}",
            "Power against time and frequency (Hann windows of half a second or a quarter of "
            "the run, three-quarter overlap; dB below each panel's peak) of the radial "
            "displacement of a casing point (fixed frame) and of the first blade's gap "
            "(rotating frame). Grey lines: the engine orders nΩ/2π; dashed: the lowest family "
            "of each nodal diameter, the casing's on top and the disk's below, labelled by "
            "diameter (docs/model.md 3.6). A response on a dashed line rings at its own "
            "frequency; one between them is forced.",
            post.plot_spectrogram(h, frequencies=sweep.info.get("group_frequencies"),
                                  n_blades=case.disk.n_blades))
        fig(group, f"forces-{omega:.2f}", f"Contact forces, {label}",
            "Total normal contact force and the force on each blade over time (N, kN or MN "
            "as the forces' size asks).",
            post.plot_contact_forces(h))
        fig(group, f"friction-{omega:.2f}", f"Friction forces, {label}",
            f"Tangential (friction) force F_t = μ F_n, μ = {h.friction:g}, pure sliding: it "
            "brakes the blades and drags the casing forward. Top: summed over the blades, "
            "with the braking torque on the disk R_b Σ F_t on the right scale and the mean "
            "(dashed); bottom: the force on each blade.",
            post.plot_friction_forces(h, tip_radius=case.disk.tip_radius))
    return out


def _history_group(h, tag: str) -> str:
    return f"Time histories at Ω = {h.omega:.2f} rad/s ({tag})"


# the 3D renders of the mode shapes, kept between runs: they cost most of the report and
# change only with the modes and the code that draws them
_RENDERS = ".renders"


def _rendered(case: Case, m: StructureModes, what: str, make) -> bytes:
    """``make()``'s image bytes for the structure ``m``, from out/report/.renders/ when the
    same modes file was drawn by the same code (post/shapes.py, this module, and the
    versions of pyvista, VTK and imageio) before, else drawn and kept (the renders of other
    modes are dropped)."""
    from rom.files import content_digest, file_digest

    modes_file = next(p for p in modes.outputs(case) if p.stem == m.name)
    key = content_digest(file_digest(modes_file).encode(), _render_code().encode(),
                         what.encode())
    where = case.out / "report" / _RENDERS
    path = where / f"{m.name}-{what}-{key}.bin"
    if path.is_file():
        return path.read_bytes()
    data = make()
    where.mkdir(parents=True, exist_ok=True)
    for old in where.glob(f"{m.name}-{what}-*.bin"):  # other modes' renders of this image
        old.unlink(missing_ok=True)
    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(data)
    return data


@functools.cache
def _render_code() -> str:
    """The digest of what draws the renders: post/shapes.py, this module, and the versions of
    pyvista, VTK and imageio (read once per process)."""
    import importlib.metadata as meta

    import post.shapes
    from rom.files import content_digest

    versions = []
    for lib in ("pyvista", "vtk", "imageio"):
        try:
            versions.append(f"{lib} {meta.version(lib)}")
        except meta.PackageNotFoundError:
            versions.append(f"{lib} -")
    return content_digest(Path(post.shapes.__file__).read_bytes(), Path(__file__).read_bytes(),
                          ", ".join(versions).encode())


def _png(image) -> bytes:
    import io

    import imageio.v3 as iio

    buf = io.BytesIO()
    iio.imwrite(buf, image, extension=".png")
    return buf.getvalue()


def run(case: Case, *, jobs: int = 1, progress: bool = False) -> dict:
    import post

    disk, casing = (read_modes(p) for p in modes.outputs(case))
    results = _frequency_results(case, disk, casing)
    sweep, histories, notes = _load_simulation(case, results["critical_speed_analytic"])
    if sweep is not None:
        results["critical_speed_numerical"] = sweep.critical_speed_numerical
        v = sweep.info.get("verdicts") or {}
        name = ("full order, rom.basis = \"auto\"" if v.get("route") == "direct" else
                sweep.info.get("basis", "pair"))
        results["basis"] = (f"{name} ({sweep.info.get('modes', 4)} modes), contact method "
                            f"{sweep.info.get('method')}")
        lo, hi = float(sweep.omega.min()), float(sweep.omega.max())
        ct = results["critical_speed_analytic"]
        if not lo <= ct <= hi:
            notes.append(f"The analytic critical speed {ct:.2f} rad/s lies outside the swept "
                         f"range {lo:g} to {hi:g} rad/s.")
    from contact import guard

    # the atlas's failing regions this case stands in (as its sweep ran, else by its keys)
    # and its contact solver's failures
    setup = guard.setup_of_sweep(sweep.info) if sweep is not None and "method" in sweep.info \
        else guard.setup_of_case(case)
    notes[:0] = guard.warnings(setup) + ([] if sweep is None else guard.failure_warnings(
        sweep.omega, sweep.solver_failures, setup.method))
    if sweep is not None:  # the linear range, by the case's [limits]
        from contact.limits import linear_range_warnings

        notes[:0] = linear_range_warnings([r.summary() for r in sweep.rows()],
                                          case.limits.yields, case.limits.max_rotation)
    from tqdm import tqdm

    study_map, map_notes = _load_map(case)
    notes += map_notes
    total = _image_count(case, sweep, histories)
    with tqdm(total=total + (study_map is not None), desc="report", unit="figure",
              disable=progress is not True) as bar:
        images = _images(case, disk, casing, results, sweep, histories, tick=bar.update)
        assert len(images) == total, "_image_count is out of step with _images"
        if study_map is not None:  # after the diagrams and the sweep
            at = next((i for i, im in enumerate(images) if im.group != "Diagrams"), len(images))
            images.insert(at, _map_image(case, study_map))
            bar.update()
    from modalrub import provenance as source

    provenance = {"this report": {"written": source.now(), **source.source()}}
    provenance.update({f"{m.name} modes ({m.model} model)": m.info for m in (disk, casing)})
    if sweep is not None:
        provenance["speed sweep"] = sweep.info
    why = {_history_group(h, tag): f"Why this speed: {reason}." for h, tag, reason in histories}
    page = post.build_report(title=case.name, results=results, images=images,
                             parameters=_parameters(case), sweep=sweep, provenance=provenance,
                             notes=notes, group_notes=why, links=True)
    target = outputs(case)[0]
    _write_figures(target.parent, images)  # before the page, which links them
    with atomic_path(target) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
    return {}


def _write_figures(where: Path, images) -> None:
    """Each image's files (ReportImage.files: fig-<key>.png or .gif, and .svg) in ``where``,
    each written atomically; fig-* files of figures no longer drawn are removed."""
    files = {}
    for image in images:
        files.update(image.files())
    for name, data in files.items():
        with atomic_path(where / name) as tmp:
            Path(tmp).write_bytes(data)
    for old in where.glob("fig-*"):
        if old.is_file() and old.name not in files:
            old.unlink(missing_ok=True)


def inputs(case: Case):
    from modalrub.stages import study

    return modes.outputs(case) + simulate.outputs(case) + \
        (study.outputs(case)[:1] if case.study.grid else [])


# the page lists every case key, so any section change redraws it (but [calibration]'s, a
# record the page does not list)
STAGE = Stage(name="report", sections=tuple(n for n in SECTIONS if n != "calibration"),
              packages=("post", "rom", "contact"), inputs=inputs, outputs=outputs, run=run)
