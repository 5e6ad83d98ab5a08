"""Shared test setup: headless SDL, no Rerun analytics, files only under tmp_path."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"
os.environ.setdefault("RERUN_ANALYTICS", "0")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
os.environ["PYGAME_HIDE_SUPPORT_PROMPT"] = "1"


@pytest.fixture
def rerun_cli_env(tmp_path: Path) -> dict[str, str]:
    """Environment for running the ``rerun`` CLI: home, config and data under tmp_path, with
    analytics disabled in its config (the CLI ignores RERUN_ANALYTICS and would otherwise write a
    first-run notice and an analytics id to the real home)."""
    home = tmp_path / "home"
    config = home / ".config"
    data = home / ".local" / "share"
    (config / "rerun").mkdir(parents=True)
    (config / "rerun" / "analytics.json").write_text(
        json.dumps(
            {
                "analytics_enabled": False,
                "analytics_id": "0" * 32,
                "metadata": {},
                "config_file_path": str(config / "rerun" / "analytics.json"),
                "data_dir_path": str(data / "rerun" / "analytics"),
            }
        )
    )
    env = dict(os.environ)
    env.update(
        HOME=str(home),
        XDG_CONFIG_HOME=str(config),
        XDG_DATA_HOME=str(data),
        XDG_CACHE_HOME=str(home / ".cache"),
        RERUN_ANALYTICS="0",
    )
    env.pop("RERUN_CLI_PATH", None)
    env.pop("RERUN_APP_ONLY", None)
    return env
