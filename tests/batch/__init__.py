"""Tests of fairspline.batch: a package, so that its conftest is batch.conftest and not the suite-wide conftest."""
