"""The CSV files hexapose writes for its plots: `#` comments, a header, numeric columns."""


def read_csv(path):
    """Columns by name, as lists of floats."""
    with open(path) as f:
        lines = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    names = lines[0].split(",")
    cols = {n: [] for n in names}
    for line in lines[1:]:
        for n, v in zip(names, line.split(",")):
            cols[n].append(float(v))
    return cols
