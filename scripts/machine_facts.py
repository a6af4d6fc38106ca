"""Facts about this machine that benchmark reports print beside their figures."""
import os


def cpu_model(default="unknown CPU"):
    """The CPU's model name from /proc/cpuinfo, or `default` where there is none."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return default


def cores():
    return os.cpu_count() or 1
