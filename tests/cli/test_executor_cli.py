"""``--workers`` and ``--scheduler`` (and ``DASK_SCHEDULER_ADDRESS``) on the command line: a
cycle Monte Carlo on a Dask cluster prints the numbers of the serial run; a scheduler that
does not answer, or a bad address, is one error line naming it, exit 2."""

from __future__ import annotations

import pytest

from cli_helpers import run, run_json

CYCLE_CSV = "time_s,speed_m_per_s\n0,0\n5,12\n25,12\n30,0\n"


@pytest.fixture
def cycle_args(tmp_path, monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    path = tmp_path / "short.csv"
    path.write_text(CYCLE_CSV)
    return ["cycle", "--model", "full", "--cycle", path, "--realizations", "4", "--seed", "5",
            "--quiet"]


def test_a_cycle_on_a_dask_cluster_prints_the_numbers_of_the_serial_run(capsys, cycle_args,
                                                                        dask_cluster,
                                                                        monkeypatch):
    serial = run_json(capsys, *cycle_args, "--workers", "1")
    assert len(set(serial["full"]["realizations_w"])) == 4
    assert run_json(capsys, *cycle_args, "--scheduler", dask_cluster) == serial  # value for value
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", dask_cluster)
    assert run_json(capsys, *cycle_args) == serial
    assert run_json(capsys, *cycle_args, "--workers", "2") == serial  # here, not on the cluster


def test_the_environment_names_the_scheduler(capsys, cycle_args, monkeypatch):
    import regensus.studies.executor as executor

    monkeypatch.setattr(executor, "CONNECT_TIMEOUT_S", 1.0)  # the refusal sooner
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://127.0.0.1:9")
    code, out, err = run(capsys, *cycle_args)
    assert (code, out) == (2, "")
    assert err == ("regensus: error: DASK_SCHEDULER_ADDRESS = 'tcp://127.0.0.1:9': must be "
                   "the address of a running Dask scheduler (no answer within 1 s)\n")


def test_an_unreachable_scheduler_is_one_line_naming_it(capsys, cycle_args):
    code, out, err = run(capsys, *cycle_args, "--scheduler", "tcp://127.0.0.1:9")
    assert (code, out) == (2, "")
    assert err == ("regensus: error: --scheduler = 'tcp://127.0.0.1:9': must be the address "
                   "of a running Dask scheduler (no answer within 5 s)\n")


@pytest.mark.parametrize("args, message", [
    (["--scheduler", "localhost"], "--scheduler = 'localhost': must be the address of a "
     "running Dask scheduler, [PROTOCOL://]HOST:PORT such as tcp://10.0.0.5:8786"),
    (["--scheduler", "tcp://127.0.0.1:9", "--workers", "2"], "--workers = 2: must not be "
     "given with --scheduler (the cluster's workers do the work)"),
    (["--workers", "0"], "--workers = 0: must be an integer from 1 to 256"),
])
def test_bad_executor_options_are_refused_before_any_work(capsys, cycle_args, args, message):
    code, out, err = run(capsys, *cycle_args, *args)
    assert (code, out, err) == (2, "", f"regensus: error: {message}\n")


def test_a_road_monte_carlo_on_a_dask_cluster_prints_the_numbers_of_the_serial_run(
        capsys, dask_cluster, monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    args = ["road", "--model", "quarter", "--realizations", "3", "--duration", "5", "--quiet"]
    assert (run_json(capsys, *args, "--scheduler", dask_cluster)
            == run_json(capsys, *args, "--workers", "1"))


def test_ctrl_c_on_a_cluster_keeps_the_pieces_and_a_local_run_finishes_them(
        capsys, cycle_args, dask_cluster, tmp_path, monkeypatch):
    import regensus.studies.pieces as pieces_module

    serial = run_json(capsys, *cycle_args, "--workers", "1")
    real, calls = pieces_module.RunPieces.save, []

    def interrupted(self, r, value):  # Ctrl-C in the parent as the second piece comes in
        calls.append(r)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(self, r, value)

    monkeypatch.setattr(pieces_module.RunPieces, "save", interrupted)
    where = tmp_path / "pieces"
    code, out, err = run(capsys, *cycle_args, "--scheduler", dask_cluster, "--resume", where)
    assert (code, out) == (130, "")
    assert err == (f"regensus: interrupted: 1 of 4 realizations saved in {where}; continue "
                   f"with --resume {where}\n")
    monkeypatch.setattr(pieces_module.RunPieces, "save", real)
    # the engine is not part of the run's identity: this machine finishes what the cluster began
    assert run_json(capsys, *cycle_args, "--workers", "2", "--resume", where) == serial


def test_a_command_with_no_parallel_work_runs_whatever_the_scheduler(capsys, monkeypatch):
    import regensus.studies.executor as executor

    monkeypatch.setattr(executor, "CONNECT_TIMEOUT_S", 1.0)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://127.0.0.1:9")  # nobody there
    args = ["road", "--model", "quarter", "--road-class", "C", "--speed", "20", "--quiet"]
    here = run_json(capsys, *args)  # expected values: nothing to send, so no connection
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS")
    assert here == run_json(capsys, *args)
    # with parallel work the scheduler is needed, and refused in one line
    code, out, err = run(capsys, *args, "--realizations", "2", "--duration", "5",
                         "--scheduler", "tcp://127.0.0.1:9")
    assert (code, out) == (2, "")
    assert err == ("regensus: error: --scheduler = 'tcp://127.0.0.1:9': must be the address "
                   "of a running Dask scheduler (no answer within 1 s)\n")


def test_a_server_that_is_no_scheduler_is_one_line_naming_it(capsys, cycle_args):
    # A port that answers with other bytes: a Dask client read a frame length from them and
    # tried to allocate exabytes ("out of memory", exit 1), then its failed shutdown printed
    # a traceback. The address is asked who it is first.
    import socket
    import threading

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()

    def answer() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:  # closed at the end of the test
                return
            conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" + b"\xff" * 64)
            conn.close()

    threading.Thread(target=answer, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    try:
        code, out, err = run(capsys, *cycle_args, "--scheduler", address)
    finally:
        server.close()
    assert (code, out) == (2, "")
    assert err == (f"regensus: error: --scheduler = '{address}': must be the address of a "
                   "running Dask scheduler (it did not answer as one)\n")
