#!/usr/bin/env python3
"""Sorts ThreadSanitizer reports into those Debian's libraries explain and those they do not.

Debian's libtbb and OpenImageIO are not built with -fsanitize=thread, so TSan cannot see the
synchronisation inside them: every hand-over between the thread that starts TBB work and a
worker (task spawn and wait happen inside libtbb.so) and every use of OIIO's own thread pool is
reported as a race. Such a report always has a thread that starts TBB work (main, or a thread
the program made, as when several Engines render at once) on one side and a TBB or OIIO frame
in a stack. A race between two TBB workers, or one without any TBB/OIIO frame, is not explained
that way and must be looked at.

  mkdir -p tsan && TSAN_OPTIONS="exitcode=0 log_path=$PWD/tsan/report" scripts/test.sh --sanitize thread
  scripts/tsan_triage.py tsan/report.*   # exit status 1 when an unexplained report is found

(log_path keeps the reports of passing tests too, which ctest --output-on-failure would not show;
a log of failed tests' output works as well.)
"""
import collections
import re
import sys

REPORT = re.compile(r"WARNING: ThreadSanitizer: ([^\n]*)\n(.*?)SUMMARY: ThreadSanitizer: ([^\n]*)", re.S)


ACCESSOR = re.compile(r"by (main thread|thread (T\d+))")
CREATED = re.compile(r"Thread (T\d+) \([^)]*\) created by [^\n]*\n(.*?)(?:\n\n|\Z)", re.S)


def side(access, creators):
    """main, app (a thread the program started, handing work to TBB like main) or worker (TBB's)."""
    m = ACCESSOR.search(access)
    if not m or m.group(1) == "main thread":
        return "main"
    return "worker" if "libtbb" in creators.get(m.group(2), "libtbb") else "app"


def classify(kind, body):
    accesses = [b for b in re.split(r"\n\n", body) if re.match(r"\s*(Read|Write|Atomic|Previous)", b.strip())]
    creators = {t: stack for t, stack in CREATED.findall(body)}
    sides = [side(a, creators) for a in accesses[:2]]
    library = "tbb::" in body or "libtbb" in body or "libOpenImageIO" in body or "libOpenEXR" in body
    # Several Engines rendering at once each run on a thread of the program's own (a viewer's, a
    # test's std::thread): those hand work to TBB exactly as main does.
    explained = library and ("main" in sides or "app" in sides)
    return explained, "%s, %s" % (kind.split(" (")[0], " vs ".join(sides))


def main(paths):
    counts = collections.Counter()
    unexplained = []
    for path in paths:
        with open(path, errors="replace") as f:
            text = f.read()
        for kind, body, summary in REPORT.findall(text):
            explained, what = classify(kind, body)
            counts[("explained" if explained else "UNEXPLAINED", what)] += 1
            if not explained:
                unexplained.append(summary + "\n" + body[:3000])
    for (verdict, what), n in counts.most_common():
        print("%6d  %-11s  %s" % (n, verdict, what))
    print("%d reports, %d unexplained" % (sum(counts.values()), len(unexplained)))
    for r in unexplained[:10]:
        print("----\n" + r)
    return 1 if unexplained else 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1:]))
