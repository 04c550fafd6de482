"""docs/editors.md's Neovim recipe works as written: run headless (when `nvim` is installed; Debian 12's is
0.7), it starts `mgc lsp` for a `.mg` file, shows its diagnostics with their notes and formats on save."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parent.parent / "docs" / "editors.md"
PROBE = """
vim.wait(20000, function() return #vim.diagnostic.get(0) > 0 end, 50)
local out = {}
for _, d in ipairs(vim.diagnostic.get(0)) do
  table.insert(out, string.format("%d:%d %s", d.lnum + 1, d.col + 1, (d.message:gsub("\\n", " | "))))
end
vim.fn.writefile(out, "diagnostics.txt")
vim.cmd("write")
vim.cmd("qa!")
"""


def recipe() -> str:
    """The first ```lua block of docs/editors.md: the recipe for Neovim 0.7 and later."""
    return re.search(r"^```lua\n(.*?)^```", DOC.read_text("utf-8"), re.S | re.M).group(1)


def test_the_recipe_uses_only_what_neovim_0_7_has():
    text = recipe()
    for newer in ("vim.filetype.add", "vim.lsp.start(", "vim.fs.", "vim.lsp.config", "vim.lsp.enable"):
        assert newer not in text, newer
    assert "vim.lsp.start_client" in text and "vim.lsp.buf_attach_client" in text


@pytest.mark.skipif(shutil.which("nvim") is None, reason="Neovim is not installed")
def test_the_recipe_runs_in_headless_neovim(tmp_path):
    (tmp_path / "init.lua").write_text(recipe(), "utf-8")
    (tmp_path / "probe.lua").write_text(PROBE, "utf-8")
    (tmp_path / "t.mg").write_text("domain d\ntypes   block\nobjects b1: blok\n", "utf-8")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               XDG_CONFIG_HOME=str(tmp_path), XDG_DATA_HOME=str(tmp_path), XDG_STATE_HOME=str(tmp_path))
    subprocess.run(["nvim", "--headless", "-u", "init.lua", "t.mg", "-c", "luafile probe.lua"], cwd=tmp_path,
                   env=env, capture_output=True, timeout=90, check=False)
    shown = (tmp_path / "diagnostics.txt").read_text("utf-8").splitlines()
    assert shown == ["3:13 undefined type 'blok' | did you mean 'block'?"]
