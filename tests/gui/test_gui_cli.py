"""``origami gui``: argument handling and the start design (no server is started)."""

from __future__ import annotations

import socket
import time

import pytest

from origami.cli import build_parser, main
from origami.errors import OrigamiError
from origami.gui.cli import GuiError, _free_port, load_initial
from origami.pattern import io as pio
from origami.pattern.model import CreasePattern


def test_parser_has_the_gui_command():
    args = build_parser().parse_args(["gui", "x.fold", "--port", "9000", "--no-browser"])
    assert (args.target, args.port, args.no_browser) == ("x.fold", 9000, True)


def test_start_designs(tmp_path):
    assert load_initial(None).to_json()["vertices"] == []
    cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
                       "BBBBV")
    pio.save(cp, tmp_path / "sq.fold")
    d = load_initial(str(tmp_path / "sq.fold"))
    assert len(d.to_json()["faces"]) == 2 and not d.can_undo
    d = load_initial("degree4_vertex")
    assert len(d.to_json()["vertices"]) == 5
    with pytest.raises(GuiError, match="no such file, built-in scene"):
        load_initial("no_such_thing")


def test_bad_port_and_busy_port(capsys):
    assert main(["gui", "--port", "0", "--no-browser"]) == 2
    assert "--port must be in 1..65535" in capsys.readouterr().err
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(GuiError, match="in use"):
            _free_port(port, 1)


def test_library_parameters_with_p():
    """``origami gui miura_ori -p m=8`` (issue 14 item 5): -p as everywhere else."""
    args = build_parser().parse_args(["gui", "miura_ori", "-p", "m=8", "-p", "n=3"])
    d = load_initial(args.target, dict(args.param))
    from origami.pattern.library import miura_ori

    assert len(d.to_json()["faces"]) == miura_ori(m=8, n=3).num_faces
    with pytest.raises(GuiError, match="parameters are for a library pattern"):
        load_initial("main_scene", {"m": 2})
    with pytest.raises(OrigamiError):  # the generator's own refusal, one line
        load_initial("miura_ori", {"m": "four"})


@pytest.mark.parametrize("name", ["Sequence", "get", "PatternError", "LIBRARY", "np",
                                  "_positive"])
def test_only_pattern_generators_are_accepted(name):
    """Issue 13 item 12: public names that are not generators are refused in one line."""
    with pytest.raises(GuiError, match="no such file, built-in scene"):
        load_initial(name)
    assert main(["gui", name, "--no-browser", "--port", "1"]) == 2


def test_port_in_time_wait_is_free_again():
    """A restart within TIME_WAIT binds (SO_REUSEADDR, like the server itself)."""
    srv = socket.socket()
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn's listener
    srv.bind(("127.0.0.1", 0))
    srv.listen()
    port = srv.getsockname()[1]
    cli = socket.create_connection(("127.0.0.1", port))
    conn, _ = srv.accept()
    conn.close()  # the server side closes first: its port goes to TIME_WAIT
    cli.recv(1)
    cli.close()
    srv.close()
    time.sleep(0.2)  # let the FIN/ACK exchange finish
    with socket.socket() as plain:  # without SO_REUSEADDR the port is still "in use"
        try:
            plain.bind(("127.0.0.1", port))
            pytest.skip("this kernel frees TIME_WAIT ports for plain binds")
        except OSError:
            pass
    assert _free_port(port, 1) == port
