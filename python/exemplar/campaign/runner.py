"""One campaign run, and the two back-ends that run many: run_one(spec) -> dict
runs `python -m exemplar.run DEMO TARGET --scenario S --no-plots --out RUNDIR`
in a subprocess (its own process group, killed whole at the timeout) and reads
its verdict; ProcessPool and RayPool both call that same run_one, one run per
worker at a time (so a worker's child CPU time is that run's).

A spec is distribution.draw()'s dict plus "run": {"demo", "dir", "timeout_s",
"args"} (cli.py adds it). Ray is imported only by RayPool."""
from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import pathlib
import re
import resource
import signal
import subprocess
import sys
import time

RUN_FORMAT = "exemplar-campaign-run"
VERDICTS = ("success", "refused", "failed", "error")
KILL_GRACE_S = 10.0


def interrupt_on_sigterm() -> None:
    """SIGTERM as Ctrl-C (KeyboardInterrupt), in the driver and in each worker: run_one then kills its
    run's process group (which has its own session, so no signal to ours reaches it) before it exits."""
    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    signal.signal(signal.SIGTERM, handler)


def run_command(spec: dict) -> list[str]:
    run, d = spec["run"], pathlib.Path(spec["run"]["dir"])
    return [sys.executable, "-m", "exemplar.run", str(run["demo"]), str(d / "target.json"),
            "--scenario", str(d / "scenario.json"), "--no-plots", "--out", str(d), *run.get("args", [])]


def children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_one(spec: dict) -> dict:
    """Run one object's closed loop; the run's record (run.json's content, which the caller writes)."""
    d = pathlib.Path(spec["run"]["dir"])
    d.mkdir(parents=True, exist_ok=True)
    (d / "target.json").write_text(json.dumps(spec["target"], indent=1) + "\n")
    (d / "scenario.json").write_text(json.dumps(spec["scenario"], indent=1) + "\n")
    for stale in ("result.json", "plan/summary.json", "nominal/summary.json"):  # a rerun's verdict must be its own
        (d / stale).unlink(missing_ok=True)
    cmd = run_command(spec)
    t0, cpu0 = time.monotonic(), children_cpu_s()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    timed_out = False
    try:
        out, err = p.communicate(timeout=float(spec["run"]["timeout_s"]))
    except subprocess.TimeoutExpired:
        timed_out = True
        out, err = kill_group(p)
    except BaseException:  # interrupted: the run's processes must not outlive the campaign
        kill_group(p)
        raise
    wall, cpu = time.monotonic() - t0, children_cpu_s() - cpu0
    (d / "run.log").write_text(out + err)
    rec = {"format": RUN_FORMAT, "version": 1, "id": spec["id"], "index": spec["index"], "seed": spec["seed"],
           "features": spec["features"], "exit": p.returncode, "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
           "host": os.uname().nodename, "command": cmd}
    rec.update(verdict_of(d, p.returncode, err, timed_out, spec["run"]["timeout_s"]))
    rec["spec"] = {k: spec[k] for k in ("target", "scenario")}
    return rec


def kill_group(p: subprocess.Popen):
    """SIGTERM to the run's process group (exemplar.run and every part it started), SIGKILL after a grace."""
    for sig, wait in ((signal.SIGTERM, KILL_GRACE_S), (signal.SIGKILL, None)):
        try:
            os.killpg(p.pid, sig)
        except ProcessLookupError:
            pass
        try:
            return p.communicate(timeout=wait)
        except subprocess.TimeoutExpired:
            continue
    return "", ""


def message(stderr: str) -> str:
    """exemplar.run's one-line reason: its last `exemplar run:` line without the tools' prefixes."""
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    tagged = [l for l in lines if l.startswith("exemplar run:")]
    text = (tagged or lines or ["no output"])[-1]
    for prefix in ("exemplar run:", "exemplar-plan:"):
        text = text.removeprefix(prefix).strip()
    return text


def reason_class(reason: str) -> str:
    """The class of a refusal: the planner's stage (the text before the first ': ' after 'no plan: '),
    e.g. 'ground role', 'joint velocity', 'forces', 'ik'; numbers, if any, as '#'. A library's
    "strategy: none of the N strategies is feasible (a: ground role; b: ik)" is classed by the
    stages that refused its strategies: 'no strategy: ground role, ik'."""
    text = reason.split("no plan:", 1)[-1].strip()
    head = text.split(": ", 1)[0] if ": " in text else text
    m = re.fullmatch(r"strategy: none of .* feasible \((.*)\)", text)
    if head == "strategy" and m:
        stages = sorted({part.split(": ", 1)[-1].strip() for part in m.group(1).split(";") if part.strip()})
        head = "no strategy: " + ", ".join(stages)
    return re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "#", head).strip() or "unknown"


def plan_summary(d: pathlib.Path, name: str):
    f = d / name / "summary.json"
    try:
        return json.loads(f.read_text()) if f.exists() else None
    except ValueError:
        return None


def strategy_of(d: pathlib.Path) -> dict:
    """The executed plan's strategy and every strategy's line (plan/summary.json, with a library), and
    whether the box was plannable where the scene expects it (nominal/: exemplar.run plans there first,
    for the simulator's first posture, then for the box as seen)."""
    plan, nominal = plan_summary(d, "plan"), plan_summary(d, "nominal")
    out = {"strategy": (plan or {}).get("strategy"), "planned_at_expected_place": nominal is not None}
    if plan is not None and plan.get("strategies") is not None:
        out["strategies"] = plan["strategies"]
    if nominal is not None and nominal.get("strategy") is not None:
        out["expected_place_strategy"] = nominal["strategy"]
    return out


def verdict_of(d: pathlib.Path, code, stderr: str, timed_out: bool, timeout_s) -> dict:
    out = {"verdict": "error", "reason": None, "reason_class": None, "failed_checks": [], "checks": {}}
    out.update(strategy_of(d))
    if timed_out:
        return {**out, "reason": f"timed out after {timeout_s} s", "reason_class": "timeout"}
    result = d / "result.json"
    if code in (0, 1) and result.exists():
        res = json.loads(result.read_text())
        checks = {k: {"value": c.get("value"), "limit": c.get("limit"), "ok": bool(c.get("ok"))}
                  for k, c in res.get("checks", {}).items()}
        failed = [k for k, c in checks.items() if not c["ok"]]
        ok = bool(res.get("success")) and code == 0
        out.update(verdict="success" if ok else "failed", failed_checks=failed, checks=checks,
                   measured=res.get("measured"), peak_planned_force_n=res.get("plan", {}).get("peak_planned_force"))
        return out
    reason = message(stderr)
    low = reason.lower()
    if code == 2 and ("no plan" in low or "refus" in low or "no strategy" in low):
        return {**out, "verdict": "refused", "reason": reason, "reason_class": reason_class(reason)}
    what = {2: "bad input", 3: "a part did not answer"}.get(code, f"exit {code}")
    return {**out, "reason": reason, "reason_class": what}


# ----------------------------------------------------------------------------- back-ends

class ProcessPool:
    """run_one on a local process pool of `jobs` workers."""

    def __init__(self, jobs: int):
        self.jobs = jobs
        self.pool = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=interrupt_on_sigterm)

    def run(self, specs):
        """(spec, record or the exception) as each finishes."""
        futures = {self.pool.submit(run_one, s): s for s in specs}
        for f in cf.as_completed(futures):
            try:
                yield futures[f], f.result()
            except Exception as e:  # noqa: BLE001 -- a worker that died: the run's verdict is error
                yield futures[f], e

    def close(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


class RayPool:
    """run_one as Ray tasks (one CPU each): on the cluster at `address`, or on a local instance of
    `jobs` CPUs. Every node needs this checkout, built, at the same path (docs/campaign.md)."""

    def __init__(self, jobs: int, address: str | None):
        import ray  # only here: the campaign without --ray never imports it

        self.ray = ray
        t0 = time.monotonic()
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
        self.startup_s = time.monotonic() - t0
        self.task = ray.remote(num_cpus=1, max_retries=0)(run_one)

    def run(self, specs):
        refs = {self.task.remote(s): s for s in specs}
        while refs:
            done, _ = self.ray.wait(list(refs), num_returns=1)
            spec = refs.pop(done[0])
            try:
                yield spec, self.ray.get(done[0])
            except Exception as e:  # noqa: BLE001 -- a task that failed: the run's verdict is error
                yield spec, e

    def close(self):
        self.ray.shutdown()
