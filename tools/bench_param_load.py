"""Benchmark: a full parameter load over MAVLink FTP (``@PARAM/param.pck``) against
PARAM_REQUEST_LIST, both against the same real `sitl --lockstep` + `autopilot --udp`, in the
same run, alternated (this VM's speed drifts), as QGroundControl does each
(tools/qgc_connect.py: FTPManager's download; every PARAM_VALUE of one list request). Prints
each method's median wall time, the ratio of the medians, and what the FTP loads sent.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from tools.qgc_connect import FtpClient, decode_param_pck, param_request_list
from tools.stack import Stack


def ftp_load(client: FtpClient) -> tuple[float, int, dict[str, int]]:
    """(seconds, parameters, requests sent) of one param.pck download and decode."""
    start = time.perf_counter()
    download = client.download()
    if download.error:
        raise RuntimeError(f"FTP download failed: {download.error}")
    count = decode_param_pck(download.data).count
    return time.perf_counter() - start, count, download.requests


def list_load(link, sysid: int) -> tuple[float, int]:
    """(seconds, parameters) of one PARAM_REQUEST_LIST until its last PARAM_VALUE."""
    start = time.perf_counter()
    count = len(param_request_list(link, sysid))
    return time.perf_counter() - start, count


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=15, help="loads of each kind (default 15)")
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    tmp = Path(tempfile.mkdtemp(prefix="bench-param-load-"))
    stack = Stack(tmp)
    try:
        stack.sitl("--lockstep")
        stack.autopilot()
        stack.wait_heartbeat()
        link = stack.gcs()
        client = FtpClient(link, stack.sysid)
        ftp_s, list_s, requests = [], [], {}
        for round_ in range(args.rounds):
            order = ("ftp", "list") if round_ % 2 == 0 else ("list", "ftp")
            for kind in order:
                if kind == "ftp":
                    seconds, n_ftp, requests = ftp_load(client)
                    ftp_s.append(seconds)
                else:
                    seconds, n_list = list_load(link, stack.sysid)
                    list_s.append(seconds)
        if n_ftp != n_list:
            raise RuntimeError(f"FTP gave {n_ftp} parameters, PARAM_REQUEST_LIST {n_list}")
    finally:
        stack.close()
        shutil.rmtree(tmp, ignore_errors=True)
    ftp_median, list_median = statistics.median(ftp_s), statistics.median(list_s)
    print(f"parameters: {n_ftp}; {args.rounds} loads of each, alternated")
    print(f"FTP @PARAM/param.pck: median {1e3 * ftp_median:.1f} ms (requests per load {requests})")
    print(f"PARAM_REQUEST_LIST:   median {1e3 * list_median:.1f} ms")
    print(f"ratio (list / FTP): {list_median / ftp_median:.1f}x")


if __name__ == "__main__":
    main()
