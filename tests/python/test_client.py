"""The Python client against the real `bblib serve` binary (BBLIB_BIN points to build/bin)."""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "clients", "python"))
from bblib import ApiError, Client, ConnectionFailed  # noqa: E402

BIN = os.environ.get("BBLIB_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "build",
                                               "bin"))

PATTERN = {"name": "p", "type": "parameter",
           "parameters": {"walking_speed": {"SpeedX": 50}, "posture": {"BodyHeight": 0.25}}}
CONFIG = {"name": "walk", "merge_type": "wta", "behaviors": {"p": 1}}


def experience(eid, velocity=45.0):
    return {"experience_id": eid, "configuration": "walk", "setup": "sim", "source": "py",
            "outcome": "ok",
            "state": {"step_hazard": 0.0, "slope_x": 0, "slope_y": 0, "roughness": 0.1},
            "performance": {"velocity_x": {"mean": velocity, "std": 2}, "velocity_y": 0,
                            "turn_rate": 0, "body_height": 250, "body_width": 890, "ssm": 150,
                            "dsa": 20, "epd": 0.7, "power": 118, "body_vibration": 3}}


class Server:
    def __init__(self, db, port=0, token=None):
        self.db, self.port, self.token = db, port, token
        self.process = None

    def start(self):
        port_file = self.db + ".port"
        if os.path.exists(port_file):
            os.remove(port_file)
        args = [os.path.join(BIN, "bblib"), "serve", "--db", self.db, "--port", str(self.port),
                "--port-file", port_file, "--no-log"]
        if self.token:
            args += ["--token", self.token]
        self.process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.time() + 20
        while time.time() < deadline:
            if os.path.exists(port_file):
                with open(port_file) as f:
                    self.port = int(f.read())
                return self
            if self.process.poll() is not None:
                raise RuntimeError("server exited: " + self.process.stderr.read().decode())
            time.sleep(0.02)
        raise RuntimeError("server did not start")

    def stop(self):
        if self.process and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            self.process.wait(timeout=10)
        return self.process.returncode

    def url(self):
        return f"http://127.0.0.1:{self.port}"


class ClientTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="bblib-py-")
        self.server = Server(os.path.join(self.dir, "lib.db"), token="t0ken").start()
        self.client = Client(self.server.url(), token="t0ken", retries=2, backoff=0.05)

    def tearDown(self):
        self.server.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_round_trip_of_the_main_calls(self):
        self.assertEqual(self.client.health()["status"], "ok")
        self.assertEqual([c["name"] for c in self.client.casebases()], ["hexapod"])
        self.client.put_behavior("hexapod", PATTERN)
        self.client.put_configuration("hexapod", CONFIG)
        self.assertEqual(self.client.configuration("hexapod", "walk")["name"], "walk")
        report = self.client.record_experiences("hexapod", [experience("a"), experience("b", 47)])
        self.assertEqual(report["stored"], 2)
        self.assertEqual(report["evaluations"][0]["n"], 2)
        again = self.client.record_experience("hexapod", experience("a"))
        self.assertEqual(again["duplicates"], 1)
        answer = self.client.query("hexapod", {
            "state": {"step_hazard": 0, "slope_x": 0, "slope_y": 0, "roughness": 0.1},
            "task": {"velocity_x": {"value": 46, "weight": 1}}})
        self.assertEqual(answer["choice"]["configuration"], "walk")
        self.assertEqual(self.client.stats("hexapod")["counts"]["experiences"], 2)
        self.assertEqual(len(self.client.evaluations("hexapod")["evaluations"]), 1)
        self.assertIn("bblib-library", self.client.export("hexapod"))
        self.assertEqual(self.client.forget("hexapod", "py")["experiences_removed"], 2)

    def test_the_example_script_runs_against_the_server(self):
        example = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients",
                               "python", "example.py")
        run = subprocess.run([sys.executable, example, "--server", self.server.url(), "--token",
                              "t0ken", "--cycles", "3"], capture_output=True, text=True,
                             timeout=60)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertIn("cycle 2 evaluation n = 3", run.stdout)
        self.assertIn("run handcrafted_walk", run.stdout)
        self.assertIn("refused as expected: 422", run.stdout)

    def test_errors_are_values_with_the_field(self):
        self.client.put_behavior("hexapod", PATTERN)
        self.client.put_configuration("hexapod", CONFIG)
        bad = experience("x")
        bad["performance"]["epd"] = "fast"
        with self.assertRaises(ApiError) as caught:
            self.client.record_experience("hexapod", bad)
        self.assertEqual(caught.exception.status, 400)
        self.assertEqual(caught.exception.details.get("field"), "/performance/epd")
        conflict = experience("y")
        self.client.record_experience("hexapod", conflict)
        with self.assertRaises(ApiError) as caught:
            self.client.record_experience("hexapod", experience("y", 99))
        self.assertEqual(caught.exception.status, 409)
        with self.assertRaises(ApiError) as caught:
            Client(self.server.url(), token="wrong").put_behavior("hexapod", PATTERN)
        self.assertEqual(caught.exception.status, 403)

    def test_retries_reach_a_server_that_comes_back(self):
        self.client.put_behavior("hexapod", PATTERN)
        self.client.put_configuration("hexapod", CONFIG)
        self.assertEqual(self.server.stop(), 0)
        restarted = Server(self.server.db, port=self.server.port, token="t0ken")
        timer = threading.Timer(0.3, restarted.start)
        timer.start()
        client = Client(self.server.url(), token="t0ken", retries=8, backoff=0.1)
        report = client.record_experience("hexapod", experience("late"))
        timer.join()
        self.server = restarted
        self.assertEqual(report["stored"], 1)
        with self.assertRaises(ConnectionFailed):
            Client("http://127.0.0.1:9", retries=1, backoff=0.01).health()


if __name__ == "__main__":
    unittest.main()
