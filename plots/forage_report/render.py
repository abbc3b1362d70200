"""Output in one place: Markdown tables, CSV files, written atomically (a temporary file
renamed), and the figure style."""

import csv
import io
import os


def md_escape(s):
    return str(s).replace("|", "\\|")


def md_table(headers, rows):
    """A Markdown table: one header row, then one row per sequence of cells."""
    out = ["| " + " | ".join(md_escape(h) for h in headers) + " |",
           "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(md_escape(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def write_text(path, text):
    """Write text to path through a temporary file in the same directory, then rename."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = os.path.join(d, "." + os.path.basename(path) + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def write_csv(path, fields, rows):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    write_text(path, buf.getvalue())
