"""Screenshots of the Rerun viewer without a screen: the viewer under Xvfb, drawing with Vulkan on
Mesa's software driver (llvmpipe), takes the screenshot itself (``rerun --screenshot-to``) and quits.

Needs the Debian packages ``xvfb``, ``mesa-vulkan-drivers`` and ``libvulkan1`` (``make setup``
installs them). The viewer runs with its own empty state folder, so a layout changed by hand in
an earlier session cannot replace the recording's blueprint. Rerun's GL backend does not start on
llvmpipe (it lacks drawing to ``R32Float``), hence Vulkan.

    python -m deltalane.replay.screenshot RECORDING.rrd|LOG.mcap OUT.png [WIDTHxHEIGHT]
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

__all__ = ["ScreenshotError", "missing_tools", "screenshot"]

DEFAULT_SIZE = "1600x1000"
"""The viewer's window [logical points] (the PNG has twice as many pixels each way)."""
TIMEOUT = 180.0
"""Longest wait for the viewer [s]: the software driver is slow."""
VULKAN_ICDS = Path("/usr/share/vulkan/icd.d")


class ScreenshotError(RuntimeError):
    """The viewer could not take the screenshot (what it printed is in the message)."""


def _rerun() -> str | None:
    here = Path(sys.executable).with_name("rerun")
    return str(here) if here.exists() else shutil.which("rerun")


def missing_tools() -> list[str]:
    """What a screenshot needs and this machine lacks (empty when it can take one)."""
    missing = []
    if shutil.which("Xvfb") is None:
        missing.append("Xvfb (Debian package xvfb)")
    if not any(VULKAN_ICDS.glob("lvp_icd*.json")):
        missing.append("Mesa's Vulkan software driver (Debian package mesa-vulkan-drivers)")
    if _rerun() is None:
        missing.append("the rerun viewer (the rerun-sdk Python package)")
    return missing


def screenshot(recording: str | Path, out: str | Path, size: str = DEFAULT_SIZE) -> Path:
    """Opens ``recording`` (an ``.rrd`` or an ``.mcap``) in the Rerun viewer on a virtual X display
    and writes its first complete frame to ``out`` (PNG)."""
    missing = missing_tools()
    if missing:
        raise ScreenshotError("cannot take a screenshot: missing " + ", ".join(missing))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="deltalane-screenshot-") as tmp:
        read, write = os.pipe()
        xvfb = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write), "-screen", "0", f"{size}x24", "-nolisten", "tcp"],
            pass_fds=(write,),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(write)
        try:
            with os.fdopen(read) as f:
                display = f.readline().strip()
            if not display:
                raise ScreenshotError("Xvfb did not start")
            runtime = Path(tmp) / "runtime"
            runtime.mkdir(mode=0o700)
            env = os.environ | {
                "DISPLAY": f":{display}",
                "WGPU_BACKEND": "vulkan",
                "XDG_RUNTIME_DIR": str(runtime),
                "XDG_DATA_HOME": str(Path(tmp) / "data"),
                "XDG_CONFIG_HOME": str(Path(tmp) / "config"),
            }
            args = [_rerun(), str(recording), "--screenshot-to", str(out), "--window-size", size]
            r = subprocess.run(
                [*args, "--hide-welcome-screen"], env=env, capture_output=True, text=True, timeout=TIMEOUT
            )
            if r.returncode != 0 or not out.exists():
                raise ScreenshotError(f"rerun exited with {r.returncode}: {r.stderr.strip()[-2000:]}")
        finally:
            xvfb.terminate()
            try:
                xvfb.wait(timeout=10)
            except subprocess.TimeoutExpired:
                xvfb.kill()
                xvfb.wait()
    return out


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    print(screenshot(*sys.argv[1:]))
