"""One resolver of a material card (issue 16): ``smcflow:NAME``, a shipped name or a file, the same in
every command (``squeeze``, ``mould``, ``material show``) and in scenes."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from smcflow.cli.main import cli
from smcflow.errors import InputError
from smcflow.rheology import DEFAULT_CARD_NAME, MaterialCard, card_path, default_card, read_card, shipped_cards
from smcflow.scenes.scene import shipped_data

SQUEEZE = ["squeeze", "--fidelity", "analytic", "--h0", "6.4e-3", "--h-end", "1.8e-3", "--R0", "0.05",
           "--speed", "5e-4"]


def test_a_shipped_card_resolves_by_prefix_by_name_and_in_scenes():
    assert DEFAULT_CARD_NAME in shipped_cards()
    path = card_path(f"smcflow:{DEFAULT_CARD_NAME}")
    assert path.is_file() and path == card_path(DEFAULT_CARD_NAME) == shipped_data(f"smcflow:{DEFAULT_CARD_NAME}")
    assert read_card(f"smcflow:{DEFAULT_CARD_NAME}") == default_card()


def test_a_card_file_resolves_relative_to_its_base(tmp_path):
    (tmp_path / "mine.toml").write_text(card_path(f"smcflow:{DEFAULT_CARD_NAME}").read_text())
    assert card_path("mine.toml", tmp_path) == tmp_path / "mine.toml"
    assert read_card(tmp_path / "mine.toml") == default_card()


@pytest.mark.parametrize("ref, message", [("smcflow:NO-SUCH-CARD", "no card of that name ships"),
                                          ("no-such-file.toml", "file not found")])
def test_an_unknown_card_names_the_shipped_ones(ref, message):
    with pytest.raises(InputError, match=message) as e:
        card_path(ref)
    assert f"smcflow:{DEFAULT_CARD_NAME}" in str(e.value)


def test_a_folder_given_as_card_is_called_a_folder(tmp_path):
    (tmp_path / "cards").mkdir()
    with pytest.raises(InputError, match=r"material card .*cards: is a folder; give a card TOML file"):
        card_path("cards", tmp_path)                 # it said "file not found" of a folder that exists
    with pytest.raises(InputError, match=r"material card .*cards: is a folder; expected a card TOML file"):
        MaterialCard.read(tmp_path / "cards")


@pytest.mark.parametrize("ref", [f"smcflow:{DEFAULT_CARD_NAME}", DEFAULT_CARD_NAME])
def test_every_command_takes_a_shipped_card(tmp_path, ref):
    runner = CliRunner()
    show = runner.invoke(cli, ["material", "show", ref])
    assert show.exit_code == 0, show.output
    assert "# derived: phi = " in show.output
    squeeze = runner.invoke(cli, [*SQUEEZE, "--material", ref])
    assert squeeze.exit_code == 0, squeeze.output
    assert "analytic squeeze: force" in squeeze.output
    # mould: the card resolves, then a mesh far beyond the machine is refused before anything runs
    mould = runner.invoke(cli, ["mould", "--material", ref, "--cell-size", "1e-4", "--out", str(tmp_path / "m")])
    assert "plane mesh of" in _error(mould) and "material card" not in _error(mould)
    assert not (tmp_path / "m").exists()


def test_every_command_refuses_an_unknown_card_with_the_same_message(tmp_path):
    runner = CliRunner()
    ref = "smcflow:NO-SUCH-CARD"
    errors = [_error(runner.invoke(cli, args)) for args in (
        ["material", "show", ref], [*SQUEEZE, "--material", ref],
        ["mould", "--material", ref, "--out", str(tmp_path / "m")])]
    expected = f"material card {ref}: no card of that name ships with smcflow"
    assert all(expected in err for err in errors), errors


def _error(result) -> str:
    """The ordinary mistake a command stopped on (``smcflow``'s main prints it as one ``error:`` line)."""
    assert isinstance(result.exception, InputError), (result.output, result.exception)
    return str(result.exception)
