"""The red-team scripts' command line: no arguments runs every targeted case (a
traceback is a finding: printed, and the next case runs); NAME ARGS runs one, its
arguments read as int, else float, else text."""
import traceback


def _value(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv, cases, names, results, claim_kpa, broke):
    """`names`: the script's globals; `broke(result)`: a result over `claim_kpa`."""
    if not argv:
        for f, a in cases:
            try:
                f(*a)
            except Exception as e:  # noqa: BLE001 - a traceback is a finding
                traceback.print_exc()
                print("%s%r: TRACEBACK %s" % (f.__name__, a, e))
        print("%d cases, %d over %.0f kPa" % (len(results), sum(1 for r in results if broke(r)),
                                             claim_kpa))
        return
    names[argv[0]](*[_value(a) for a in argv[1:]])
