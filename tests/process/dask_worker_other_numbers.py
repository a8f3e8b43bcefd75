"""Preloaded into a `dask worker` (--preload) by test_campaign_scheduler: the worker then
reports another reference digest, as one with another NumPy or libm would."""

import campaign.runs


def _other() -> str:
    return "0123456789abcdef"


campaign.runs.reference_digest = _other
