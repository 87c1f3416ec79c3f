"""The Python module against the CLI (its independent truth here): the same checksums, the same
messages, views that see the solver's memory. Run by ctest (FF_BINARY, FF_SOURCE_DIR set)."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import fiberflow

FF = os.environ["FF_BINARY"]
ROOT = os.environ["FF_SOURCE_DIR"]
TORUS = f"{ROOT}/scenes/torus.toml"


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def summary_of(path):
    with open(path) as f:
        return json.load(f)


def cli(args, cwd):
    """fiberflow run ARGS: (status, stderr, summary or None)."""
    out = os.path.join(cwd, "out")
    r = subprocess.run([FF, "run", "--quiet", "--out", out] + args, cwd=cwd, capture_output=True,
                       text=True, timeout=600)
    s = os.path.join(out, "summary.json")
    return r.returncode, r.stderr, summary_of(s) if os.path.exists(s) else None


def cli_message(scene_text, cwd):
    """The one line the CLI prints for a scene file of this text, without 'fiberflow: error: '."""
    path = os.path.join(cwd, "scene.toml")
    write(path, scene_text)
    status, err, _ = cli([path], cwd)
    assert status == 2 and err.startswith("fiberflow: error: "), err
    return err[len("fiberflow: error: "):].rstrip("\n")


def ring(n=40, r=0.2, z=0.5):
    a = 2 * np.pi * np.arange(n) / n
    return np.column_stack([0.5 + r * np.cos(a), 0.5 + r * np.sin(a), np.full(n, z)])


class Module(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="ff_py_")

    def test_torus_checksum_is_the_clis_in_both_precisions(self):
        for precision in ("double", "float"):
            sim = fiberflow.Simulation(TORUS, set={"grid": 32}, precision=precision, threads=2)
            sim.step(12), sim.step(8)
            status, err, summary = cli([TORUS, "--set", "grid=32", "--steps", "20",
                                        "--precision", precision], self.dir)
            self.assertEqual(status, 0, err)
            self.assertEqual(sim.state_checksum(), summary["state_checksum"], precision)
            self.assertEqual(sim.steps_done, 20)

    def test_a_view_sees_a_step_without_a_copy_and_is_read_only(self):
        sim = fiberflow.Simulation(TORUS, set={"grid": 32})
        u, v, w = sim.velocity
        p = sim.pressure
        for a in (u, v, w, p):
            self.assertEqual(a.shape, (32, 32, 32))
            self.assertEqual(a.dtype, np.float64)
            self.assertFalse(a.flags.writeable)
            sy, sz = a.strides[1] // 8, a.strides[0] // 8
            self.assertEqual(a.strides[2], 8)
            self.assertGreater(sy, 32)  # padded rows and planes (documented)
            self.assertGreaterEqual(sz, 32 * sy)
        before = u.copy()
        sim.step()
        self.assertGreater(np.abs(u - before).max(), 0)  # the same memory, changed by the step
        self.assertTrue(np.shares_memory(u, sim.velocity[0]))
        with self.assertRaises(ValueError):
            u[0, 0, 0] = 1.0
        with self.assertRaises(ValueError):
            p[...] = 0.0
        f = fiberflow.Simulation(TORUS, set={"grid": 32}, precision="float").velocity[2]
        self.assertEqual(f.dtype, np.float32)

    def test_bad_input_raises_the_clis_message_and_the_process_goes_on(self):
        cases = [
            ({"gird": 32}, "gird = 32\n"),
            ({"grid": 31}, "grid = 31\n"),
            ({"torus": {"stiffness": -1.0}}, "[torus]\nstiffness = -1.0\n"),
            ({"fluid.mu": 0.5}, '"fluid.mu" = 0.5\n'),  # a dotted name is not a table
        ]
        fib = '[[fibers]]\nlaw = "linear"\nstiffness = 1.0\nspacing = 0.03\npoints = '
        pts = ring()
        nan = pts.copy()
        nan[3, 0] = np.nan
        cases += [
            ({"fibers": [{"points": pts[:, :2], "law": "linear", "stiffness": 1.0, "spacing": 0.03}]},
             fib + str(pts[:, :2].tolist()) + "\n"),
            ({"fibers": [{"points": pts.astype(str), "law": "linear", "stiffness": 1.0,
                          "spacing": 0.03}]},
             fib + str(pts.astype(str).tolist()).replace("'", '"') + "\n"),
            ({"fibers": [{"points": nan, "law": "linear", "stiffness": 1.0, "spacing": 0.03}]},
             fib + str(nan.tolist()) + "\n"),
        ]
        for scene, text in cases:
            with self.assertRaises(fiberflow.InputError) as e:
                fiberflow.Simulation(scene)
            self.assertEqual(str(e.exception), cli_message(text, self.dir), scene)
        self.assertIn("column x is not finite", cli_message(cases[-1][1], self.dir))
        # a (n, 2) array: the row it fails at and what it holds, as an array, not a "list"
        self.assertIn("must be an array of [x, y, z] rows of 3 numbers: row 0 has 2 values",
                      cli_message(cases[4][1], self.dir))
        with self.assertRaises(fiberflow.InputError):
            fiberflow.Simulation(TORUS, set=["grid=7"])
        with self.assertRaises(fiberflow.InputError):
            fiberflow.Simulation(TORUS, precision="half")
        self.assertEqual(fiberflow.Simulation(TORUS, set={"grid": 8}).grid, 8)  # still alive

    def test_numpy_fibers_are_the_csv_fibers_bit_for_bit(self):
        pts = np.vstack([ring(40, 0.2, 0.4), ring(40, 0.2, 0.6)])
        ids = np.repeat([0, 1], 40)
        rows = "\n".join(f"{i},{x!r},{y!r},{z!r}" for i, (x, y, z) in zip(ids, pts.tolist()))
        write(os.path.join(self.dir, "f.csv"), "fiber,x,y,z\n" + rows + "\n")
        keys = {"law": "linear", "stiffness": 1.0, "spacing": 0.03}
        write(os.path.join(self.dir, "s.toml"),
            'grid = 32\nsteps = 5\n[[fibers]]\nfile = "f.csv"\nlaw = "linear"\n'
            "stiffness = 1.0\nspacing = 0.03\n")
        status, err, summary = cli([os.path.join(self.dir, "s.toml")], self.dir)
        self.assertEqual(status, 0, err)
        sim = fiberflow.Simulation({"grid": 32, "fibers": [dict(points=pts, fiber=ids, **keys)]})
        sim.step(5)
        self.assertEqual(sim.state_checksum(), summary["state_checksum"])
        self.assertEqual(sim.fiber_sizes(), [40, 40])
        self.assertEqual(sim.points().shape, (80, 3))
        self.assertEqual(sim.forces().shape, (80, 3))
        self.assertEqual(sim.tensions().shape, (80,))
        link = 2 * 0.2 * np.sin(np.pi / 40)  # each point's dq ds: spacing times its link
        np.testing.assert_allclose(sim.weights(), np.full(80, 0.03 * link), rtol=1e-12)

    def test_a_blow_up_is_its_own_exception_and_keeps_the_last_good_state(self):
        sim = fiberflow.Simulation(TORUS, set={"grid": 16})  # the 64^3 dt at 16^3: unstable
        good = None
        with self.assertRaises(fiberflow.Unstable) as e:
            for _ in range(100):
                good = (sim.steps_done, sim.state_checksum())
                sim.step()
        self.assertIn("CFL number", str(e.exception))
        self.assertEqual((sim.steps_done, sim.state_checksum()), good)
        self.assertTrue(math.isfinite(sim.diagnostics()["kinetic_energy"]))

    def test_the_gil_is_released_while_stepping(self):
        # Python runs beside the step: the longest pause of a loop in this thread while another
        # thread steps is far below the step's duration (held, it would be all of it).
        import threading
        import time
        sim = fiberflow.Simulation(TORUS, set={"grid": 32}, threads=1)
        worker = threading.Thread(target=sim.step, args=(150,))
        t0 = last = time.perf_counter()
        gap = 0.0
        worker.start()
        refused = 0
        while worker.is_alive():
            now = time.perf_counter()
            gap, last = max(gap, now - last), now
            try:
                sim.points()  # while it steps: refused, not raced
            except fiberflow.InputError as e:
                refused += "busy in another thread" in str(e)
        duration = time.perf_counter() - t0
        worker.join()
        self.assertEqual(sim.steps_done, 150)
        self.assertGreater(duration, 0.2)
        self.assertLess(gap, 0.5 * duration)
        self.assertGreater(refused, 0)
        self.assertEqual(sim.points().shape[1], 3)  # free again

    def test_ctrl_c_stops_a_step_loop_after_the_step_under_way(self):
        # SIGINT 0.3 s into sim.step(100000) (the fluid alone, a body force): KeyboardInterrupt
        # within a step, at a whole step: the state a fresh simulation reaches in as many steps.
        import signal
        import threading
        import time
        scene = {"scene": "fibers", "grid": 16,
                 "fluid": {"body_force": {"amplitude": [1.0, 0, 0], "wavenumber": [0, 1, 0]}}}
        sim = fiberflow.Simulation(scene, threads=1)
        threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
        t0 = time.perf_counter()
        with self.assertRaises(KeyboardInterrupt):
            sim.step(100000)
        self.assertLess(time.perf_counter() - t0, 5.0)
        done = sim.steps_done
        self.assertGreater(done, 0)
        self.assertLess(done, 100000)
        fresh = fiberflow.Simulation(scene, threads=1)
        fresh.step(done)
        self.assertEqual(sim.state_checksum(), fresh.state_checksum())
        sim.step(2), fresh.step(2)  # and it steps on
        self.assertEqual(sim.state_checksum(), fresh.state_checksum())

    def test_checkpoint_and_restart_continue_bit_for_bit_in_python_and_the_cli(self):
        for scene in (TORUS, {"grid": 32, "steps": 10}):
            a = fiberflow.Simulation(scene, set={"grid": 32})
            a.step(3)
            ck = os.path.join(self.dir, "a.ck")
            a.checkpoint(ck)
            self.assertFalse(os.path.exists(ck + ".scene.toml"))  # self-contained
            b = fiberflow.restart(ck)
            self.assertEqual(b.steps_done, 3)
            a.step(4), b.step(4)
            self.assertEqual(a.state_checksum(), b.state_checksum())
            status, err, summary = cli(["--restart", ck, "--steps", "4"], self.dir)
            self.assertEqual(status, 0, err)
            self.assertEqual(summary["state_checksum"], a.state_checksum())
        with self.assertRaises(fiberflow.InputError):
            fiberflow.restart(os.path.join(self.dir, "missing.ck"))


if __name__ == "__main__":
    unittest.main()
