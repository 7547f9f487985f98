"""A fingerprint of what this build's simulator computes, for outputs shipped with the
repository (docs/paper-quick): two trials of each model profile on the demo setting, every
figure of `forage-sim run --json` but the build id, hashed. Two builds with the same
fingerprint give the same trials on it; a change of the model changes it, so a shipped
output made by an older model is found stale (tests/scripts/test_shipped_outputs.py).
"""
import hashlib
import json
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROFILES = ("SPEC", "CPFA_ARGOS", "IANT_ARGOS_MPFA", "IANT_ARGOS_CPFA")
FILE_NAME = "model_fingerprint.txt"


def fingerprint(forage_sim):
    """The fingerprint (64 hex digits) of the forage-sim at `forage_sim`."""
    digest = hashlib.sha256()
    config = os.path.join(ROOT, "configs", "demo.textproto")
    for profile in PROFILES:
        out = subprocess.run([forage_sim, "run", config, "--trials", "2", "--seed", "1",
                              "--set", f"model.profile={profile}", "--set", "length_seconds=120",
                              "--json"], capture_output=True, text=True, check=True).stdout
        report = json.loads(out)
        report.pop("build_id", None)
        digest.update(json.dumps(report["trials"], sort_keys=True).encode())
    return digest.hexdigest()


def write(forage_sim, out_dir):
    """Writes the fingerprint of `forage_sim` into OUT_DIR/model_fingerprint.txt."""
    with open(os.path.join(out_dir, FILE_NAME), "w") as f:
        f.write(fingerprint(forage_sim) + "\n")
