"""What the studies that hold each condition against the first listed (the
time steps, the swept values) add: agreement.csv and its report section."""

from quicksand_analysis.lazy import lazy


def against_first_tables(result):
    from quicksand_analysis.studies.agreement import against_first_rows

    return {"agreement.csv": against_first_rows(result, "agreement")}


def against_first_section(each, what):
    """The report section, `each` naming one condition ("Each time step"), `what` them all."""
    blocks = lazy("quicksand_analysis.reports.studies", "against_first_blocks")
    return lambda result: blocks(result, "agreement", each, what)
