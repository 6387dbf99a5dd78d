"""`python -m hmimic ...` (what `hmimic train --nproc N` hands to torchrun)."""

from hmimic.cli.main import run

run()
