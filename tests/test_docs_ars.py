"""docs/results.md's section on ARS on the stiff tasks, against its committed records: the linear
fits of the damper (``figures/<task>/ars/linear_fit_noise_*.md``), each pilot's config, training
curve and EvalCallback history (``figures/<task>/ars/<pilot>/``), the ridge record and the
baselines' held-out scores."""

from __future__ import annotations

import json
import re

import yaml

from tests.docs_claims import DOCS, FIGURES, flat, section

HEADING = "### ARS on the stiff tasks"
TASKS = ("DeployStiff-v2", "RetrieveStiff-v2")


def body(start: str = HEADING) -> str:
    """The results.md section whose heading starts with ``start``."""
    page = DOCS["results.md"]
    heading = next(line for line in page.splitlines() if line.startswith(start))
    return section(page, heading)


def rows(label: str, start: str = HEADING) -> list[list[str]]:
    """The cells of the section's table rows that start with ``| label |``."""
    return [
        [cell.strip() for cell in line.strip().strip("|").split("|")]
        for line in body(start).splitlines()
        if line.startswith(f"| {label} |")
    ]


def record_row(text: str, label: str) -> list[str]:
    line = next(row for row in text.splitlines() if row.startswith(f"| {label} |"))
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def ars_dir(task: str):
    return FIGURES / task / "ars"


def baseline(task: str, label: str) -> list[str]:
    return record_row((FIGURES / task / "baselines.md").read_text(), label)


def test_the_linear_fit_table_is_its_records():
    for task in TASKS:
        (cells,) = rows(task)[:1]
        fits = {
            noise: (ars_dir(task) / f"linear_fit_noise_{noise}.md").read_text()
            for noise in ("0", "0.02")
        }
        for text in fits.values():
            assert record_row(text, "shaping + damper")[1] == cells[1]
            assert "--episodes 100" in text and "on 32 of its runs" in text
        assert record_row(fits["0"], "linear fit of the damper")[1] == cells[2]
        assert record_row(fits["0.02"], "linear fit of the damper")[1] == cells[3]
        smooth = baseline(task, "smooth open loop (1 - cos)")[1].split(" [")[0]
        assert cells[4] == smooth


def test_the_fit_prose_is_its_records():
    text = flat(body())
    deploy = (ars_dir("DeployStiff-v2") / "linear_fit_noise_0.02.md").read_text()
    fit = record_row(deploy, "linear fit of the damper")
    damper = record_row(deploy, "shaping + damper")
    assert f"(return {fit[2]} against {damper[2]})" in text
    retrieve = (ars_dir("RetrieveStiff-v2") / "linear_fit_noise_0.02.md").read_text()
    early = re.search(r"slack_early (\d+)", record_row(retrieve, "linear fit of the damper")[4])
    assert f"({early.group(1)} episodes slack early)" in text


def pilot_rows() -> list[list[str]]:
    return [r for task in TASKS for r in rows(task) if r[1].startswith("`") and "pilot" in r[1]]


def test_every_pilot_row_is_its_config_curve_and_evaluations():
    checked = 0
    for cells in pilot_rows():
        task, pilot = cells[0], cells[1].strip("`")
        path = ars_dir(task) / pilot
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert cells[2] == f"{hp['delta_std']:g}, {hp['learning_rate']:g}"
        assert cells[3] == f"{hp['n_delta']} ({hp['n_top']}) x {hp['candidate_episodes']}"
        curve = json.loads((path / "training.json").read_text())["rollout/ep_rew_mean"]
        assert cells[4] == f"{curve[-1][0] / 1e6:.1f}M"
        history = json.loads((path / "evaluations.json").read_text())
        assert cells[5] == ", ".join(f"{r:.1f}" for r in history["mean_return"])
        assert cells[6] == f"{100 * history['success_rate'][-1]:.0f} %"
        n, early = history["episodes"], history["fail_slack_early"][-1]
        assert cells[7] == f"{early} of {n} slack early"
        checked += 1
    assert checked >= 6


def test_the_scale_prose_is_the_baselines_records():
    text = flat(body())
    for label in ("open-loop sine law", "smooth open loop (1 - cos)", "shaping + damper"):
        returns = [baseline(t, label)[2].split(" ±")[0] for t in TASKS]
        assert f"{returns[0]} and {returns[1]}" in text, label
    hold = (FIGURES / "DeployStiff-v2" / "hold_path" / "task.md").read_text()
    alpha0 = record_row(hold, "hold")[1].split(" (")[0]
    assert f"{alpha0} on DeployStiff-v2" in text


def test_the_ridge_prose_is_its_record():
    record = (ars_dir("DeployStiff-v2") / "ridge_std0.01_best.md").read_text()
    text = flat(body())
    own = record_row(record, "the run's policy")[2]
    assert f"From {own}" in text

    def returns(scale: str, all_weights: bool) -> list[float]:
        out = []
        for line in record.splitlines():
            if line.startswith("| ") and line.split("|")[1].strip().endswith(f"s = {scale}"):
                name = line.split("|")[1]
                if ("all weights" in name) == all_weights:
                    out.append(float(line.split("|")[3]))
        return out

    for scale in ("0.003", "0.03"):
        block = returns(scale, False)
        assert f"{min(block):.1f} and {max(block):.1f}" in text or (
            f"{min(block):.1f} to {max(block):.1f}" in text
        ), scale
    for scale in ("0.003", "0.01", "0.03"):
        every = returns(scale, True)
        assert f"{min(every):.1f} to {max(every):.1f}" in text, scale


def test_the_horizon_pilot_table_is_its_evaluations():
    for task in TASKS:
        history = json.loads((ars_dir(task) / "horizon_pilot" / "evaluations.json").read_text())
        (cells,) = [r for r in rows(task) if r[1].endswith("M") and "," in r[1]]
        assert cells[1] == ", ".join(f"{t / 1e6:.1f}M" for t in history["timesteps"])
        assert cells[2] == ", ".join(f"{r:.1f}" for r in history["mean_return"])
        n = history["episodes"]
        assert cells[3] == ", ".join(f"{round(s * n)}" for s in history["success_rate"])
        for cell, key in zip(cells[4:], ("slack_early", "slack_late", "length"), strict=True):
            assert cell == ", ".join(str(c) for c in history[f"fail_{key}"]), (task, key)
    curve = json.loads((ars_dir(TASKS[0]) / "horizon_pilot" / "training.json").read_text())
    assert f"stopped at {curve['rollout/ep_rew_mean'][-1][0] / 1e6:.1f}M" in flat(body())


def test_the_drift_table_is_its_records():
    for stats, label in (("11520000", "11.5M"), ("23040000", "23.0M")):
        record = (ars_dir(TASKS[0]) / "horizon_pilot" / f"drift_stats_{stats}.md").read_text()
        assert "--model checkpoints/model_11520000_steps.zip" in record
        assert f"--stats checkpoints/model_vecnormalize_{stats}_steps.pkl" in record
        expected = record_row(record, "the run's policy")[1:]
        (cells,) = [r for r in rows("11.5M") if r[1] == label]
        assert cells[2:] == expected


def test_the_frozen_statistics_pilot_prose_is_its_records():
    text = flat(body())
    histories, stops = [], []
    for task in TASKS:
        path = ars_dir(task) / "warmup_frozen_pilot"
        histories.append(json.loads((path / "evaluations.json").read_text()))
        curve = json.loads((path / "training.json").read_text())["rollout/ep_rew_mean"]
        stops.append(f"{curve[-1][0] / 1e6:.1f}M")
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert hp["warmup_episodes"] == 64 and hp["horizon_start"] == 250
    assert f"stopped at {stops[0]} and {stops[1]}" in text
    first = [h["mean_return"][0] for h in histories]
    assert f"(returns {first[0]:.1f} and {first[1]:.1f})" in text
    assert f"At the first evaluation ({histories[0]['timesteps'][0] / 1e6:.1f}M;" in text
    assert all(h["fail_slack_early"][0] == h["episodes"] for h in histories)
    online = json.loads((ars_dir(TASKS[0]) / "horizon_pilot" / "evaluations.json").read_text())
    passed = online["episodes"] - online["fail_slack_early"][0]
    assert f"passed the start on {passed} of {online['episodes']}" in text


def test_the_held_out_table_is_its_reports():
    for task in TASKS:
        report = (ars_dir(task) / "horizon_pilot" / "heldout" / "results.md").read_text()
        label = f"ars (from scratch, docs/figures/{task}/ars/horizon_pilot/best_model.zip)"
        scores = record_row(report, label)
        (cells,) = [r for r in rows(task) if r[1].endswith("M") and "," not in r[1]]
        assert cells[2] == scores[1] and cells[3] == scores[2].split(" ±")[0]
        failures = record_row(report.split("| policy | failures |")[1], label)
        assert cells[4] == failures[2].split(" (")[0]
        first = record_row(report.split("| policy | step 0 |")[1], label)[1]
        assert cells[6] == first
        history = json.loads((ars_dir(task) / "horizon_pilot" / "evaluations.json").read_text())
        best = history["timesteps"][history["mean_return"].index(max(history["mean_return"]))]
        assert cells[1] == f"{best / 1e6:.1f}M"
        assert cells[7] == baseline(task, "smooth open loop (1 - cos)")[1].split(" [")[0]


def test_the_preserved_pilots_prose_is_their_records():
    text = flat(body())
    for name, at in (("preserved_raw_pilot", 0), ("preserved_warmup_pilot", -1)):
        histories = [
            json.loads((ars_dir(t) / name / "evaluations.json").read_text()) for t in TASKS
        ]
        returns = [h["mean_return"][at] for h in histories]
        assert (
            f"{returns[0]:.1f} and {returns[1]:.1f} at {histories[0]['timesteps'][at] / 1e6:.1f}M"
            in text
        )
        assert all(
            h["fail_slack_early"] == [h["episodes"]] * len(h["timesteps"]) for h in histories
        )
        stops = [
            json.loads((ars_dir(t) / name / "training.json").read_text())["rollout/ep_rew_mean"][
                -1
            ][0]
            for t in TASKS
        ]
        assert f"stopped at {stops[0] / 1e6:.1f}M and {stops[1] / 1e6:.1f}M" in text


def test_ars_yml_is_the_horizon_pilots_recipe():
    shipped = yaml.safe_load(
        (FIGURES.parent.parent / "train" / "hyperparams" / "ars.yml").read_text()
    )
    recipe = dict(shipped["default"])
    pilot = yaml.safe_load((ars_dir(TASKS[0]) / "horizon_pilot" / "config.yml").read_text())
    pilot = dict(pilot["hyperparams"])
    assert recipe.pop("obs_stats") == "online" and "obs_stats" not in pilot  # the default
    assert recipe.pop("n_timesteps") == 30_000_000 and pilot.pop("n_timesteps") == 80_000_000
    assert pilot.pop("backend") == "sb3" and recipe == pilot  # the run records its backend
    assert "its budget cut to 30M, the pilot ran 27.3M" in flat(body())


def test_the_commands_the_section_quotes_are_its_records():
    text = flat(body())
    record = (ars_dir("DeployStiff-v2") / "ridge_std0.01_best.md").read_text()
    command = record.splitlines()[0].strip("`").split(" --out ")[0]
    assert command in text
    slack = record_row(record, "the run's policy")[3]
    assert f"({slack} for the `std0.01_pilot`'s best policy" in text


REPAIR = "### ARS: why the frozen and preserved statistics"


def repair_body() -> str:
    return body(REPAIR)


def repair_rows(label: str) -> list[list[str]]:
    return rows(label, REPAIR)


def test_the_constant_fields_are_the_offset_and_the_previous_action():
    from tether_env.envs.core import observation_layout

    layout = observation_layout(3, 2)
    assert (layout.index.offset, layout.width("offset")) == (15, 3)
    assert (layout.index.prev_action, layout.width("prev_action")) == (30, 3)
    text = flat(repair_body())
    assert "`offset` (fields 15-17) and `prev_action` (30-32)" in text


def test_the_statistics_check_table_is_its_records():
    check = ars_dir("DeployStiff-v2") / "statistics_check"
    names = sorted(p.name for p in check.iterdir())
    assert len(names) == 4
    for name in names:
        (cells,) = repair_rows(f"`{name}`")
        path = check / name
        curve = json.loads((path / "training.json").read_text())["rollout/ep_rew_mean"]
        assert cells[3] == f"{curve[0][1]:.1f}" and cells[4] == f"{curve[-1][1]:.1f}"
        assert curve[-1][0] == 309632  # 0.31M
        git = json.loads((path / "run.json").read_text())["git"]
        assert git["commit"].startswith(cells[2]) and git["dirty"] is False
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert hp["obs_stats"] == cells[1].split(",")[0]
        assert hp["horizon_start"] == 250 and hp["n_timesteps"] == 300000
        assert (hp.get("warmup_episodes", 0) == 64) == (
            "warm-up of 64" in cells[1] or "same" in cells[1]
        )
        assert (hp["normalize"].get("clip_obs") == 1e6) == ("clip_obs: 1e6" in cells[1])


def test_the_repaired_pilot_table_is_its_evaluations():
    for task in TASKS:
        path = ars_dir(task) / "preserved_fix_pilot"
        history = json.loads((path / "evaluations.json").read_text())
        assert len(history["timesteps"]) == 10
        pick = [0, 2, 4, 6, 9]  # every other evaluation, and the last
        (cells,) = [r for r in repair_rows(task) if r[1].startswith("5.8M")]
        assert cells[1] == ", ".join(f"{history['timesteps'][i] / 1e6:.1f}M" for i in pick)
        assert cells[2] == ", ".join(f"{history['mean_return'][i]:.1f}" for i in pick)
        n = history["episodes"]
        assert cells[3] == ", ".join(f"{round(history['success_rate'][i] * n)}" for i in pick)
        for cell, key in zip(cells[4:], ("slack_early", "slack_late", "length"), strict=True):
            assert cell == ", ".join(str(history[f"fail_{key}"][i]) for i in pick), (task, key)
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert hp["obs_stats"] == "preserved" and hp["warmup_episodes"] == 64
        assert hp["n_timesteps"] == 70_000_000  # the raised budget of the resume
        run = json.loads((path / "run.json").read_text())
        assert run["git"]["commit"].startswith("cd3fd11")
        assert f"{run['total_timesteps'] / 1e6:.1f}M" == "30.1M"  # the first segment's end
        curve = json.loads((path / "training.json").read_text())["rollout/ep_rew_mean"]
        assert f"{curve[-1][0] / 1e6:.1f}M" == "60.8M"
    text = flat(repair_body())
    assert (
        "resumed at 30.1M with the budget raised to 70M, and was stopped by hand at 60.8M" in text
    )
    retrieve = json.loads(
        (ars_dir("RetrieveStiff-v2") / "preserved_fix_pilot" / "evaluations.json").read_text()
    )
    assert retrieve["fail_length"][6] == 31 and max(retrieve["fail_slack_early"][1:]) == 10
    assert "31 of 32 by 41.6M" in text and "at most 10 slacken early afterwards" in text
    deploy = json.loads(
        (ars_dir("DeployStiff-v2") / "preserved_fix_pilot" / "evaluations.json").read_text()
    )
    passing = [deploy["episodes"] - e for e in deploy["fail_slack_early"][2:]]
    assert f"{min(passing)} to {max(passing)} keep passing it" in text
    assert f"{deploy['mean_return'][4]:.1f} to {deploy['mean_return'][-1]:.1f}" in text


def test_the_triage_pilot_table_is_its_records():
    for task, name, config_key, value in (
        ("RetrieveStiff-v2", "preserved_mlp16_pilot", "policy", "MlpPolicy"),
        ("DeployStiff-v2", "preserved_lr0.01_pilot", "learning_rate", 0.01),
    ):
        (cells,) = [r for r in repair_rows(task) if r[1] == f"`{name}`"]
        path = ars_dir(task) / name
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert hp[config_key] == value and hp["obs_stats"] == "preserved"
        assert hp["warmup_episodes"] == 64 and hp["horizon_start"] == 250
        curve = json.loads((path / "training.json").read_text())["rollout/ep_rew_mean"]
        assert cells[3] == f"{curve[-1][0] / 1e6:.1f}M"
        history = json.loads((path / "evaluations.json").read_text())
        linear = json.loads(
            (ars_dir(task) / "preserved_fix_pilot" / "evaluations.json").read_text()
        )
        for cell, h in ((cells[4], history), (cells[5], linear)):
            assert h["timesteps"][0] == 5_776_000
            n = h["episodes"]
            assert (
                cell == f"{h['mean_return'][0]:.1f}, {h['fail_slack_early'][0]} of {n} slack early"
            )
    mlp = ars_dir("RetrieveStiff-v2") / "preserved_mlp16_pilot" / "config.yml"
    policy_kwargs = yaml.safe_load(mlp.read_text())["hyperparams"]["policy_kwargs"]
    assert policy_kwargs == "dict(net_arch=[16], activation_fn=nn.Tanh)"


def test_the_length_stage_table_is_its_reports_and_configs():
    weights = {"DeployStiff-v2": (1500.0, 700.0), "RetrieveStiff-v2": (3000.0, 1200.0)}
    for task in TASKS:
        path = ars_dir(task) / "preserved_fix_length_stage"
        report = (path / "results.md").read_text()
        label = "ars (EvalCallback best)"
        scores = record_row(report, label)
        failures = record_row(report.split("| policy | failures |")[1], label)
        (cells,) = [r for r in repair_rows(task) if r[1].endswith("%") and len(r) == 9]
        assert cells[1] == scores[1].split(" [")[0] and cells[2] == scores[2].split(" ±")[0]
        assert cells[3:5] == scores[3:5]
        assert cells[5] == failures[2].split(" (")[0] and cells[6] == failures[3].split(" (")[0]
        assert cells[7] == f"{failures[5].split(' (')[0]}: {failures[6]}"
        assert cells[8] == baseline(task, "smooth open loop (1 - cos)")[1].split(" [")[0]
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        reward = hp["env_kwargs"]["reward"]
        assert (reward["final_length"], reward["collapse"]) == weights[task]
        assert hp["n_timesteps"] == 62_000_000 and hp["obs_stats"] == "preserved"
        assert json.loads((path / "run.json").read_text())["git"]["commit"].startswith("2e183df")
        history = json.loads((path / "evaluations.json").read_text())
        assert history["timesteps"][6] == 41_585_600 and len(history["timesteps"]) == 10
    text = flat(repair_body())
    retrieve = json.loads(
        (
            ars_dir("RetrieveStiff-v2") / "preserved_fix_length_stage" / "evaluations.json"
        ).read_text()
    )
    assert retrieve["fail_length"][7:] == [30, 30, 30]
    assert "30 of 32 EvalCallback episodes fail on length at 47.3M, 53.1M and 58.9M" in text
    deploy = json.loads(
        (ars_dir("DeployStiff-v2") / "preserved_fix_length_stage" / "evaluations.json").read_text()
    )
    assert f"from {deploy['mean_return'][6]:.1f} (41.6M) to {deploy['mean_return'][9]:.1f}" in text
    damper = record_row(
        (ars_dir("RetrieveStiff-v2") / "preserved_fix_length_stage" / "results.md").read_text(),
        "shaping + damper",
    )
    assert f"against the damper's {damper[3]}" in text and f"against {damper[4]}" in text


def test_the_larger_step_table_is_its_evaluations_and_reports():
    for task in TASKS:
        path = ars_dir(task) / "preserved_fix_length_stage_lr0.01"
        history = json.loads((path / "evaluations.json").read_text())
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        assert hp["learning_rate"] == 0.01 and hp["delta_std"] == 0.003
        assert hp["n_timesteps"] == 82_000_000
        (cells,) = [r for r in repair_rows(task) if r[1].startswith("58.9M, 67.9M")]
        picks = range(len(history["timesteps"]) - 4, len(history["timesteps"]))
        assert cells[1] == ", ".join(f"{history['timesteps'][i] / 1e6:.1f}M" for i in picks)
        assert cells[2] == ", ".join(f"{history['mean_return'][i]:.1f}" for i in picks)
        for cell, key in zip(cells[3:], ("slack_early", "slack_late", "length"), strict=True):
            assert cell == ", ".join(str(history[f"fail_{key}"][i]) for i in picks), (task, key)
        report = (path / "results.md").read_text()
        assert record_row(report, "ars (final model)")[1].startswith("0.0 %")
    text = flat(repair_body())
    early = [
        record_row(
            (ars_dir(t) / "preserved_fix_length_stage_lr0.01" / "results.md")
            .read_text()
            .split("| policy | failures |")[1],
            "ars (final model)",
        )[2].split(" (")[0]
        for t in ("RetrieveStiff-v2", "DeployStiff-v2")
    ]
    assert f"with {early[0]} and {early[1]} episodes slack early" in text


PHASE = "### ARS: a late stage along the schedule phase"
STIFF_R = "RetrieveStiff-v2"


def phase_body() -> str:
    return flat(body(PHASE))


def phase_rows(label: str) -> list[list[str]]:
    return rows(label, PHASE)


def test_the_phase_solve_table_is_its_record():
    path = ars_dir(STIFF_R) / "phase_stage_seed11_adam"
    record = (path / "phase_solve_62M.md").read_text()
    command = record.splitlines()[0].strip("`").split(" --out ")[0]
    assert "--iterations 3" in command and "--episodes 100" in command
    assert (path / "model_62032832_steps.zip").is_file()
    for label, ours in (("the run's policy", "the run's policy"), ("moved by the solve", None)):
        mine = record_row(record, label)
        (cells,) = phase_rows(ours or "moved by the solve (3 Newton steps)")
        assert cells[1:4] == mine[1:4]  # success, return, slack fraction
        assert cells[4] == mine[4].replace("_", " ")  # the failures
        assert cells[5] == mine[6]  # the mean length errors (the first actions left out)
    total = re.search(r"the total move of the phase weights: (\([^)]*\))", record).group(1)
    assert f"moves the three phase weights by {total}" in phase_body()


def test_the_seed_11_stage_table_is_its_evaluations_and_configs():
    table = [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in body(PHASE).splitlines()
        if line.startswith("| `phase_stage_seed11")
    ]
    assert len(table) == 5
    for cells in table:
        path = ars_dir(STIFF_R) / cells[0].strip("`")
        history = json.loads((path / "evaluations.json").read_text())
        shown = dict(
            (float(m.group(1)), (m.group(2), int(m.group(3))))
            for m in re.finditer(r"([\d.]+)M: (-?[\d.]+) \((\d+)\)", cells[4])
        )
        assert shown, cells
        for i, t in enumerate(history["timesteps"]):
            if round(t / 1e6, 1) in shown:
                ret, length = shown[round(t / 1e6, 1)]
                assert f"{history['mean_return'][i]:.1f}" == ret, (cells[0], t)
                assert history["fail_length"][i] == length, (cells[0], t)
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        stage = hp["subspace"]
        assert stage["fields"] == [18] and stage["delta_std"] == 0.05
        assert f"step {stage['learning_rate']:g}" in cells[3]
        assert ("adam" in cells[3]) == (stage.get("step") == "adam")
        reward = hp["env_kwargs"].get("reward", {})
        assert ("3000" in cells[3]) == (reward.get("final_length") == 3000.0)
        assert ("tolerance weight 0" in cells[3]) == (reward.get("tolerance") == 0.0)


def test_the_fresh_seed_rows_are_their_evaluations_and_reports():
    table = [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in body(PHASE).splitlines()
        if re.match(r"\| \d{4,} \|", line)
    ]
    assert len(table) >= 2
    picks = ("5.8M", "11.5M", "23.1M", "28.8M", "34.6M", "46.1M")
    for cells in table:
        path = ars_dir(STIFF_R) / f"phase_stage_seed{cells[0]}"
        history = json.loads((path / "evaluations.json").read_text())
        index = {f"{t / 1e6:.1f}M": i for i, t in enumerate(history["timesteps"])}
        success = [
            f"{100 * history['success_rate'][index[p]]:.0f} %" if p in index else "-" for p in picks
        ]
        assert cells[1] == ", ".join(success), cells[0]
        report = (path / "results.md").read_text()
        final = record_row(report, "ars (final model)")[1].split(" [")[0]
        best = record_row(report, "ars (EvalCallback best)")[1].split(" [")[0]
        assert cells[3].startswith(f"{final} / {best}"), cells[0]
        hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
        recipe = yaml.safe_load(
            (FIGURES.parent.parent / "train" / "hyperparams" / "ars.yml").read_text()
        )
        entry = {**recipe["default"], **recipe[f"tether_env/{STIFF_R}"], "backend": "sb3"}
        assert entry.pop("tied_groups") == "tethers"  # the entry since the twelfth session
        assert hp == entry, cells[0]


def test_the_held_out_paragraph_is_its_paired_record():
    path = ars_dir(STIFF_R) / "phase_stage_seed286705" / "heldout"
    paired = json.loads((path / "paired.json").read_text())["paired"]
    summaries = json.loads((path / "results.json").read_text())["summaries"]
    text = phase_body()
    agent = summaries[paired["a"]]
    low, high = (100 * x for x in agent["success_ci95"])
    assert f"{100 * agent['success_rate']:.1f} % [{low:.1f}, {high:.1f}] on 200 held-out" in text
    smooth, damper = summaries[paired["b"]], summaries["shaping + damper"]
    assert f"the smooth law {100 * smooth['success_rate']:.1f} %" in text
    assert f"the damper {100 * damper['success_rate']:.1f} %" in text
    assert f"fails in {paired['only_a']} and the reverse in {paired['only_b']}" in text
    assert f"exact McNemar p = {paired['p_value']:.2f}" in text
    # the agent shipped until the twelfth session: its record kept beside the run's
    shipped = json.loads((path.parent / "shipped_results.json").read_text())
    assert shipped["summary"]["success_rate"] == agent["success_rate"]
    assert "It was shipped as `agents/pretrained/RetrieveStiff-v2/ars` until the twelfth" in text


def test_the_thousand_paired_episodes_are_their_record():
    path = ars_dir(STIFF_R) / "phase_stage_seed286705" / "heldout_1000"
    paired = json.loads((path / "paired.json").read_text())
    assert paired["episodes"] == 1000 and "--episodes 1000" in paired["command"]
    p = paired["paired"]
    text = phase_body()
    assert f"scores {100 * p['success_a']:.1f} %" in text
    assert f"against the smooth law's {100 * p['success_b']:.1f} %" in text
    assert f"{p['only_a']} episodes where only the agent succeeds, {p['only_b']} where" in text
    assert f"exact McNemar p = {p['p_value']:.3f}" in text
    ci = record_row((path / "results.md").read_text(), "ars (from scratch, shipped)")[1]
    assert f"{100 * p['success_a']:.1f} % [" in ci and ci in text
    readme = flat((FIGURES.parent.parent / "README.md").read_text())
    assert (
        f"{100 * p['success_a']:.1f} % on 1000 paired held-out episodes against the smooth "
        f"law's {100 * p['success_b']:.1f} % (exact McNemar p = {p['p_value']:.3f}" in readme
    )


def test_the_readme_retrieve_stiff_ars_claims_are_their_records():
    readme_text = (FIGURES.parent.parent / "README.md").read_text()
    readme = flat(readme_text)
    runs = ars_dir(STIFF_R)
    summaries = json.loads(
        (runs / "phase_stage_seed286705" / "heldout" / "results.json").read_text()
    )["summaries"]
    agent = next(v for k, v in summaries.items() if k.startswith("ars"))
    smooth, damper = summaries["smooth open loop (1 - cos)"], summaries["shaping + damper"]
    assert (
        f"on its own 200, {100 * agent['success_rate']:.1f} % against "
        f"{100 * smooth['success_rate']:.1f} %, and the damper {100 * damper['success_rate']:.1f} %"
        in readme
    )
    shipped = json.loads(
        (FIGURES.parent.parent / "agents/pretrained" / STIFF_R / "ars" / "results.json").read_text()
    )["summary"]
    # the shipped ars is the tied recipe's since the twelfth session (test_docs_ars_tied.py)
    assert f"| {100 * shipped['success_rate']:.1f} % (`ars`, from scratch); " in readme_text
    report = (runs / "phase_stage_seed504350" / "results.md").read_text()
    final = record_row(report, "ars (final model)")[1].split(" [")[0]
    best = record_row(report, "ars (EvalCallback best)")[1].split(" [")[0]
    assert f"504350, ends at {final} (its best policy {best})" in readme
    solve = (runs / "phase_stage_seed11_adam" / "phase_solve_62M.md").read_text()
    solved = record_row(solve, "moved by the solve")[1].split(".")[0]
    assert f"a policy at {solved} % lies three phase weights away" in readme


def test_the_fresh_seed_wall_times_are_their_run_records():
    for line in body(PHASE).splitlines():
        if re.match(r"\| \d{4,} \|", line):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            run = json.loads(
                (ars_dir(STIFF_R) / f"phase_stage_seed{cells[0]}" / "run.json").read_text()
            )
            assert cells[4].startswith(f"{run['train_wall_s'] / 60:.0f} min"), cells[0]
