#!/usr/bin/python3
"""Makes an N-slice CT series from the shared 28-slice head series, for the intake benchmark.

Slice k is shared slice (k mod 28) with new Study/Series/SOP Instance UIDs, InstanceNumber k+1 and an
ImagePositionPatient k * SPACING mm along the slice normal from the first slice (even spacing, the source's
orientation), so the result is one plain, evenly spaced series. Written to a temporary folder given on the command
line; never into the repository. Needs Debian's python3-pydicom.

    scripts/bench/make_long_series.py ../shared/data/dicom/ct-head-ge-tilt /tmp/ct500 500
"""
import os
import sys

import numpy as np
import pydicom
from pydicom.uid import generate_uid


def main():
    src, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    spacing = float(sys.argv[4]) if len(sys.argv) > 4 else 0.625
    files = sorted(os.path.join(src, f) for f in os.listdir(src) if f.endswith(".dcm"))
    slices = [pydicom.dcmread(f) for f in files]
    os.makedirs(out, exist_ok=True)
    study, series, frame = generate_uid(), generate_uid(), generate_uid()
    first = slices[0]
    iop = np.array([float(x) for x in first.ImageOrientationPatient])
    normal = np.cross(iop[:3], iop[3:])
    p0 = np.array([float(x) for x in first.ImagePositionPatient])
    for k in range(n):
        d = slices[k % len(slices)]
        d.StudyInstanceUID, d.SeriesInstanceUID, d.FrameOfReferenceUID = study, series, frame
        sop = generate_uid()
        d.SOPInstanceUID = sop
        d.file_meta.MediaStorageSOPInstanceUID = sop
        d.InstanceNumber = k + 1
        d.SeriesDescription = "generated %d-slice benchmark series" % n
        d.ImagePositionPatient = [float("%.4f" % v) for v in p0 + k * spacing * normal]
        d.SliceThickness = spacing
        d.SliceLocation = float("%.4f" % (k * spacing))
        d.save_as(os.path.join(out, "%04d.dcm" % k))
    print(series)


if __name__ == "__main__":
    main()
