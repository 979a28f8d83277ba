"""Benchmark: campaign throughput serial and on 1 and 2 Dask workers, and scheduler overhead.

Run ``python benchmarks/bench_campaign.py [n_cases]`` (default 240; three interleaved
rounds, the best of each mode is printed). One Latin-hypercube
campaign (strength, size, crossing height and offset of the Vicroy preset, 20 m path
spacing, chunks of 12 cases, a 4 x 12 lattice) is computed

1. by a plain serial loop over the cases (no store, no Dask): the baseline;
2. by ``run_campaign(serial=True)`` (the same plus the Zarr store);
3. by ``run_campaign`` on a LocalCluster of 1 and of 2 workers (processes, one thread
   each), the clusters started before the clock (their start-up is printed apart).

It prints cases per second and each ratio to the baseline (same run, same machine), the
scheduler's overhead per task (no-op tasks submitted and gathered, and the same count of
campaign chunks), the bytes a task carries, and the time to write one chunk. Timings only:
nothing here is a pass/fail test.
"""

from __future__ import annotations

import pickle
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def spec(n: int):
    from studies.campaign import parse_spec

    return parse_spec(
        {
            "campaign": {
                "design": "lhs",
                "samples": n,
                "seed": 1,
                "spacing_m": 20.0,
                "chunk_size": 12,
            },
            "lattice": {"n_chord": 4, "n_span": 12},
            "parameters": {
                "strength_scale": {"range": [0.6, 1.4]},
                "size_scale": {"range": [0.7, 1.3]},
                "crossing_height_m": {"range": [250.0, 650.0]},
                "lateral_offset_m": {"range": [0.0, 800.0]},
            },
        }
    )


def plain_loop(s) -> np.ndarray:
    """Every case in a plain loop: the baseline (same engines, no store, no scheduler)."""
    from threadpoolctl import threadpool_limits

    from studies.campaign.metrics import CaseRun, evaluate
    from studies.campaign.parameters import case_setup
    from studies.campaign.runner import configuration_coefficients, configuration_key
    from studies.campaign.spec import build_design

    design = build_design(s)
    with threadpool_limits(limits=1, user_api="blas"):
        configs = {}
        out = np.empty((design.n_cases, len(s.metrics)))
        for i in range(design.n_cases):
            case = design.case(i)
            key = configuration_key(case)
            if key not in configs:
                configs[key] = configuration_coefficients(key, s.n_chord, s.n_span)
            coefficients, controls = configs[key]
            out[i] = evaluate(
                CaseRun(case_setup(case), coefficients, controls, s.spacing), s.metrics
            )
    return out


def noop(x):
    return x


def scheduler_overhead(client, n: int = 2000) -> float:
    """Seconds per no-op task, submitted one by one and gathered (wall / n)."""
    client.gather([client.submit(noop, i, pure=False) for i in range(50)])  # warm
    t = time.perf_counter()
    futures = [client.submit(noop, i, pure=False) for i in range(n)]
    client.gather(futures)
    return (time.perf_counter() - t) / n


def _same(path, ref, metrics) -> bool:
    from studies.campaign import open_results

    got = open_results(path)
    return all(
        np.array_equal(got[m].values, ref[:, j], equal_nan=True) for j, m in enumerate(metrics)
    )


def main(n: int = 240, rounds: int = 3) -> None:
    import logging

    import distributed

    for name in list(logging.root.manager.loggerDict):
        if name.startswith("distributed"):
            logging.getLogger(name).setLevel(logging.ERROR)  # start/stop notes, not timings

    from studies.campaign import run_campaign
    from studies.campaign.runner import configuration_coefficients
    from studies.campaign.spec import build_design

    s = spec(n)
    tmp = Path(tempfile.mkdtemp(prefix="bench-campaign-"))
    clusters = {}
    try:
        plain_loop(spec(12))  # imports and caches warm, outside the clock
        for workers in (1, 2):
            t = time.perf_counter()
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=50,
            )
            client = distributed.Client(cluster)
            # warm the workers' imports (casadi, scipy) outside the clock
            run_campaign(spec(12), tmp / f"warm{workers}.zarr", client=client, progress=False)
            clusters[workers] = (cluster, client, time.perf_counter() - t)
        times = {"loop": [], "serial": [], 1: [], 2: []}
        cpu = []
        same = {"serial": True, 1: True, 2: True}
        blas = {}
        for r in range(rounds):  # interleaved rounds: a busy machine slows all modes alike
            t, c = time.perf_counter(), time.process_time()
            ref = plain_loop(s)
            times["loop"].append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
            t = time.perf_counter()
            run_campaign(s, tmp / f"serial{r}.zarr", serial=True, progress=False)
            times["serial"].append(time.perf_counter() - t)
            same["serial"] &= _same(tmp / f"serial{r}.zarr", ref, s.metrics)
            for workers in (1, 2):
                client = clusters[workers][1]
                t = time.perf_counter()
                run = run_campaign(s, tmp / f"w{workers}-{r}.zarr", client=client, progress=False)
                times[workers].append(time.perf_counter() - t)
                blas[workers] = run.blas_threads
                same[workers] &= _same(tmp / f"w{workers}-{r}.zarr", ref, s.metrics)
        best = {k: min(v) for k, v in times.items()}
        points = int(6000 / np.cos(np.radians(3)) / 20) + 1
        print(
            f"{n} cases, {s.n_chunks} chunks of {s.chunk_size}, 20 m spacing ({points} path "
            f"points per case); best of {rounds} interleaved rounds"
        )
        print(
            f"plain serial loop          {best['loop']:7.2f} s  {n / best['loop']:7.1f} "
            f"cases/s  (baseline; CPU {1e3 * min(cpu) / n:.1f} ms per case, which the "
            "machine's load does not stretch)"
        )
        print(
            f"run_campaign(serial=True)  {best['serial']:7.2f} s  {n / best['serial']:7.1f} "
            f"cases/s  ratio {best['loop'] / best['serial']:.2f}   bits equal the loop: "
            f"{same['serial']}"
        )
        for workers in (1, 2):
            print(
                f"{workers} worker(s), BLAS {blas[workers]}    {best[workers]:7.2f} s  "
                f"{n / best[workers]:7.1f} cases/s  ratio {best['loop'] / best[workers]:.2f}   "
                f"bits equal the loop: {same[workers]}   (cluster start + warm-up "
                f"{clusters[workers][2]:.1f} s)"
            )
        client = clusters[2][1]
        per_task = scheduler_overhead(client)
        per_chunk = best[2] / s.n_chunks
        print(
            f"scheduler overhead         {1e6 * per_task:7.0f} us per no-op task (2000 "
            "submitted one by one and gathered, 2 workers)"
        )
        print(
            f"campaign chunk             {1e3 * per_chunk:7.1f} ms wall per chunk of "
            f"{s.chunk_size} cases on 2 workers: overhead share {per_task / per_chunk:.1%}"
        )
        design = build_design(s)
        cases = design.cases(*design.chunk(0))
        coefficients = configuration_coefficients(("twin-jet",), s.n_chord, s.n_span)
        print(
            f"bytes per task: cases {len(pickle.dumps(cases))}, result "
            f"{len(pickle.dumps((np.zeros((12, len(s.metrics))), np.ones(12, np.int8))))}; "
            f"per configuration, coefficients + controls {len(pickle.dumps(coefficients))} "
            "(once per worker)"
        )
        from studies.campaign.store import open_store

        store = open_store(tmp / "serial0.zarr", design)
        values = np.zeros((s.chunk_size, len(s.metrics)))
        status = np.ones(s.chunk_size, dtype=np.int8)
        t = time.perf_counter()
        for _ in range(20):
            store.write_chunk(0, values, status)
        print(
            f"store write                {1e3 * (time.perf_counter() - t) / 20:7.1f} ms per "
            "chunk (values, status, done flag)"
        )
    finally:
        for cluster, client, _ in clusters.values():
            client.close()
            cluster.close()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 240)
