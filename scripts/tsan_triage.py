#!/usr/bin/env python3
"""Sorts ThreadSanitizer reports into those Debian's libraries explain and those they do not.

Debian's libtbb and OpenImageIO are not built with -fsanitize=thread, so TSan cannot see the
synchronisation inside them: every hand-over between the thread that starts TBB work and a
worker (task spawn and wait happen inside libtbb.so) and every use of OIIO's own thread pool is
reported as a race. Such a report always has the main thread on one side and a TBB or OIIO frame
in a stack. A race between two workers, or one without any TBB/OIIO frame, is not explained that
way and must be looked at.

  mkdir -p tsan && TSAN_OPTIONS="exitcode=0 log_path=$PWD/tsan/report" scripts/test.sh --sanitize thread
  scripts/tsan_triage.py tsan/report.*   # exit status 1 when an unexplained report is found

(log_path keeps the reports of passing tests too, which ctest --output-on-failure would not show;
a log of failed tests' output works as well.)
"""
import collections
import re
import sys

REPORT = re.compile(r"WARNING: ThreadSanitizer: ([^\n]*)\n(.*?)SUMMARY: ThreadSanitizer: ([^\n]*)", re.S)


def classify(kind, body):
    accesses = [b for b in re.split(r"\n\n", body) if re.match(r"\s*(Read|Write|Atomic|Previous)", b.strip())]
    sides = ["main" if "by main thread" in a else "worker" for a in accesses[:2]]
    library = "tbb::" in body or "libtbb" in body or "libOpenImageIO" in body or "libOpenEXR" in body
    explained = library and "main" in sides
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
