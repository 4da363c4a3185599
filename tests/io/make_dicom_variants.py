#!/usr/bin/python3
"""Test objects the scanners make, generated from the shared classic CT series with pydicom (Debian python3-pydicom).

  make_dicom_variants.py enhanced SRC_DIR OUT_FILE   one Enhanced CT Image object holding every slice of SRC_DIR as
      a frame: per-frame PlanePositionSequence (each slice's ImagePositionPatient), shared PlaneOrientation,
      PixelMeasures and PixelValueTransformation (RescaleSlope/Intercept); the classic top-level geometry tags are
      removed, so only the functional groups place the frames.
  make_dicom_variants.py mosaic SRC_FILE OUT_FILE    a Siemens-style MR mosaic: the slice marked ImageType
      ...\\MOSAIC, Modality MR, Manufacturer SIEMENS, NumberOfImagesInMosaic (0019,100A) = 4.
"""
import os
import sys

import pydicom
from pydicom.dataset import Dataset
from pydicom.sequence import Sequence
from pydicom.uid import generate_uid, ExplicitVRLittleEndian


def item(**kw):
    d = Dataset()
    for k, v in kw.items():
        setattr(d, k, v)
    return d


def enhanced(src, out):
    files = sorted(os.path.join(src, f) for f in os.listdir(src) if f.endswith(".dcm"))
    slices = [pydicom.dcmread(f) for f in files]
    # Frames in an order that is not the spatial one (the loader must sort by position, as for files).
    order = list(range(1, len(slices), 2)) + list(range(0, len(slices), 2))
    first = slices[0]
    d = first.copy()
    d.SOPClassUID = "1.2.840.10008.5.1.4.1.1.2.1"  # Enhanced CT Image Storage
    d.file_meta.MediaStorageSOPClassUID = d.SOPClassUID
    d.SOPInstanceUID = generate_uid()
    d.file_meta.MediaStorageSOPInstanceUID = d.SOPInstanceUID
    d.file_meta.TransferSyntaxUID = ExplicitVRLittleEndian
    d.SeriesInstanceUID = generate_uid()
    d.NumberOfFrames = len(slices)
    for kw in ("ImagePositionPatient", "ImageOrientationPatient", "PixelSpacing", "SliceThickness",
               "RescaleSlope", "RescaleIntercept", "SliceLocation", "InstanceNumber"):
        if kw in d:
            delattr(d, kw)
    d.SharedFunctionalGroupsSequence = Sequence([item(
        PlaneOrientationSequence=Sequence([item(ImageOrientationPatient=first.ImageOrientationPatient)]),
        PixelMeasuresSequence=Sequence([item(PixelSpacing=first.PixelSpacing, SliceThickness=first.SliceThickness)]),
        PixelValueTransformationSequence=Sequence([item(RescaleSlope=first.RescaleSlope,
                                                        RescaleIntercept=first.RescaleIntercept,
                                                        RescaleType="HU")]))])
    d.PerFrameFunctionalGroupsSequence = Sequence([item(
        PlanePositionSequence=Sequence([item(ImagePositionPatient=slices[i].ImagePositionPatient)]))
        for i in order])
    d.PixelData = b"".join(slices[i].PixelData for i in order)
    d.save_as(out, write_like_original=False)


def mosaic(src, out):
    d = pydicom.dcmread(src)
    d.ImageType = ["ORIGINAL", "PRIMARY", "M", "ND", "MOSAIC"]
    d.Modality = "MR"
    d.Manufacturer = "SIEMENS"
    d.SOPClassUID = "1.2.840.10008.5.1.4.1.1.4"
    d.file_meta.MediaStorageSOPClassUID = d.SOPClassUID
    block = d.private_block(0x0019, "SIEMENS MR HEADER", create=True)
    block.add_new(0x0A, "US", 4)
    d.save_as(out)


if __name__ == "__main__":
    {"enhanced": enhanced, "mosaic": mosaic}[sys.argv[1]](sys.argv[2], sys.argv[3])
