"""Campaign resume after a change, and labels that could mislead: a changed instance is a new
one, nothing is merged across changes, a report counts what the campaign holds now."""

from __future__ import annotations

import re

import sqlite3

from hostile import campaign_file, report_text, run_campaign_cli


def test_changed_preset_under_the_same_label_is_a_new_instance(capsys, here):
    out = here / "runs"
    body = '[[instances]]\nfile = "{}"\nlabel = "ds"\npreset = "{}"\n'
    from uavplan.datasets import dataset_path

    dataset2 = dataset_path("gmcm2019-2")
    toml = campaign_file(here, body.format(dataset2, "gmcm2019-2"))
    assert "2 run(s) done" in run_campaign_cli(capsys, toml, out)
    assert "109,342.28" in report_text(capsys, out)
    campaign_file(here, body.format(dataset2, "gmcm2019-1"))
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    text = report_text(capsys, out)
    assert "106,545.93" in text and "109,342.28" not in text  # dataset 2 under dataset 1's limits


def test_changed_limits_or_file_contents_are_not_merged(capsys, here):
    out = here / "runs"
    field = here / "mine.csv"
    from uavplan.datasets import dataset_path

    field.write_bytes(dataset_path("gmcm2019-2").read_bytes())
    toml = campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\npreset = "gmcm2019-2"\n')
    run_campaign_cli(capsys, toml, out)
    campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\nlimits = [20, 10, 15, 20, 20, 0.0011]\n')
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\npreset = "gmcm2019-2"\n')
    assert "0 run(s) done, 0 failed, 2 skipped" in run_campaign_cli(capsys, toml, out)  # the first spec again
    lines = field.read_text().splitlines()
    moved = lines[5].split(",")
    moved[1] = repr(float(moved[1]) + 1500.0)  # one point moved 1.5 km: same label, another field
    lines[5] = ",".join(moved)
    field.write_text("\n".join(lines) + "\n")
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    with sqlite3.connect(out / "results.sqlite") as connection:
        digests = connection.execute("SELECT COUNT(DISTINCT digest) FROM instances").fetchone()[0]
        runs = connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert digests == 3 and runs == 6


def test_shrunk_seeds_report_only_the_current_seeds(capsys, here):
    out = here / "runs"
    toml = campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds2"\n', seeds=4)
    run_campaign_cli(capsys, toml, out)
    campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds2"\n', seeds=2)
    assert "0 run(s) done, 0 failed, 2 skipped" in run_campaign_cli(capsys, toml, out)
    from uavplan.experiments.report import current_runs
    from uavplan.experiments.store import Store

    with Store(out, create=False, readonly=True) as store:
        spec, rows = store.campaigns()["hostile"], store.runs("hostile")
    assert len(rows) == 4 and len(current_runs(spec, rows)) == 2
    text = report_text(capsys, out)
    assert "4" not in [cell.strip() for line in text.splitlines() if line.startswith("| ds2") for cell in
                       line.split("|")[3:4]]


def test_labels_that_slug_alike_get_their_own_figures(capsys, here):
    out = here / "runs"
    toml = campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds 1"\n'
                               '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds-1"\npreset = "gmcm2019-1"\n')
    run_campaign_cli(capsys, toml, out)
    report_text(capsys, out)
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert len(figures) == len(set(figures)) and len(figures) >= 2
    stems = {name.rsplit("-", 1)[0] for name in figures}
    assert len([name for name in figures if "ds-1" in name]) == len(figures) and len(stems) >= 2


def test_report_escapes_html_in_labels(capsys, here):
    out = here / "runs"
    label = "<script>alert(1)</script>|x"
    toml = campaign_file(here, f'[[instances]]\nfile = "gmcm2019-2"\nlabel = "{label}"\n')
    run_campaign_cli(capsys, toml, out)
    text = report_text(capsys, out)
    html = (out / "report.html").read_text(encoding="utf-8")
    # every "<" backslash-escaped (CommonMark renders it as text): no tag in the Markdown
    assert re.search(r"(?<!\\)<script", text) is None and "\\<script>alert(1)\\</script>\\|x" in text
    assert "<script>alert(1)</script>" not in html
