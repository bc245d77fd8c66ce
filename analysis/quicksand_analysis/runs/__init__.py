"""Reading run files: the series and snapshots, RF smoothing, onsets, the
q-curve classes, per-run summaries, the porosity-order gate."""
