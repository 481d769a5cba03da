"""The results layer: what a run leaves in its output folder, written by the harness and read by
the reports through the same definitions (docs/results.md, docs/expectations.md).

    schema.py        file names, statuses and their order, records in and out, the summary
                     derived from the records
    cases.py         case rows: each directed case, the search and the bias verdict of a cell
    expectations.py  the baseline of known failures and how it maps a row's and a case's status
    baseline.py      `conformance baseline`: a run's unexpected results as an expectations file
    pictures.py      how the diff and mask pictures encode error and tolerance, and their legends

It imports the judge (the bias verdict of a cell) and the contract, never the harness, the
reference or a backend, so `reports/` can read a folder without starting anything.
"""
