"""Figures and visual exports: the paper's Figures 1-7, the studies' and the
loading tests' figures, force chains, the ParaView sidecar."""
