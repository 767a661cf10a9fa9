from __future__ import annotations

import lmpath.prior as prior


def test_public_exports_resolve_and_registry_lists_the_backends() -> None:
    assert sorted(prior.__all__) == prior.__all__
    for name in prior.__all__:
        assert getattr(prior, name) is not None
    assert prior.segmenters.names() == ("clipseg", "context", "default", "learned", "sam3")


def test_importing_the_prior_does_not_import_torch() -> None:
    import subprocess
    import sys

    code = "import sys, lmpath.prior, lmpath.cli; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
