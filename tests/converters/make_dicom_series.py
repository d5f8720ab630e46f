#!/usr/bin/python3
"""Writes a DICOM series with pydicom (a third-party writer) from raw voxels,
for the tests of libisc's DICOM reader (tests/converters/test_dicom.cpp).

  make_dicom_series.py RAW OUTDIR --dims X,Y,Z --dtype uint8|int8|uint16|int16|uint32|int32
      [--spacing DC,DR,DZ] [--orientation R1,R2,R3,C1,C2,C3] [--origin X,Y,Z]
      [--step SX,SY,SZ] [--syntax explicit|implicit|big|rle] [--slope S] [--intercept I]
      [--per-slice-slope] [--bits-stored B] [--garbage-high-bits] [--drop K]
      [--duplicate K] [--uid UID] [--modality CT] [--description TEXT]
      [--compressed [--compressed-syntax UID]] [--reverse-names]

RAW holds X*Y*Z voxels, x fastest, little endian. Slice k (z = k) goes to a
file whose name does not follow k (shuffled), at ImagePositionPatient origin +
k * step, where step defaults to DZ times the normal row x column.
PixelSpacing is DR\\DC (between rows, between columns), DICOM's order.
--syntax rle compresses the pixels with pydicom's own RLE Lossless encoder
(PS3.5 Annex G), the data set in explicit VR little endian.
--compressed encapsulates the raw samples under a compressed transfer syntax
(JPEG-LS lossless, or --compressed-syntax UID): not a real stream of it.
"""
import argparse
import os
import random
import sys

import numpy as np
import pydicom
from pydicom.dataset import Dataset, FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, ImplicitVRLittleEndian, ExplicitVRBigEndian, RLELossless, generate_uid

CT_IMAGE = "1.2.840.10008.5.1.4.1.1.2"
JPEG_LS_LOSSLESS = "1.2.840.10008.1.2.4.80"


def floats(text, n):
    v = [float(x) for x in text.split(",")]
    assert len(v) == n, text
    return v


SYNTAX = {"explicit": ExplicitVRLittleEndian, "implicit": ImplicitVRLittleEndian, "big": ExplicitVRBigEndian,
          "rle": ExplicitVRLittleEndian}


def new_file(a, name, sop_class, sop_uid, transfer_syntax, uids, modality):
    """A PS3.10 file of one SOP instance of the series; uids = (series, study, frame of reference)."""
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = sop_uid
    meta.TransferSyntaxUID = transfer_syntax
    ds = FileDataset(name, {}, file_meta=meta, preamble=b"\0" * 128)
    ds.is_little_endian = a.syntax != "big"
    ds.is_implicit_VR = a.syntax == "implicit"
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = sop_uid
    ds.SeriesInstanceUID, ds.StudyInstanceUID, ds.FrameOfReferenceUID = uids
    ds.Modality = modality
    ds.SeriesDescription = a.description
    return ds


def set_image_pixel(ds, nx, ny, dtype, stored):
    """The Image Pixel module of a monochrome image of nx x ny `dtype` samples."""
    bits = dtype.itemsize * 8
    ds.Rows = ny
    ds.Columns = nx
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.BitsAllocated = bits
    ds.BitsStored = stored
    ds.HighBit = stored - 1
    ds.PixelRepresentation = 1 if dtype.kind == "i" else 0


def set_native_pixels(ds, a, pixels, dtype):
    """Uncompressed PixelData in the byte order of the transfer syntax, or
    with --syntax rle the same samples RLE Lossless compressed by pydicom."""
    ds.PixelData = pixels.astype(dtype.newbyteorder(">" if a.syntax == "big" else "<")).tobytes()
    ds["PixelData"].VR = "OB" if dtype.itemsize == 1 else "OW"
    if a.syntax == "rle":
        ds.compress(RLELossless, pixels.astype(dtype))


def ds_text(v):
    # DS values are at most 16 characters.
    s = "%.10g" % v
    return s if len(s) <= 16 else "%.8g" % v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("raw")
    ap.add_argument("out")
    ap.add_argument("--dims", required=True)
    ap.add_argument("--dtype", required=True)
    ap.add_argument("--spacing", default="1,1,1")
    ap.add_argument("--orientation", default="1,0,0,0,1,0")
    ap.add_argument("--origin", default="0,0,0")
    ap.add_argument("--step", default="")
    ap.add_argument("--syntax", default="explicit", choices=["explicit", "implicit", "big", "rle"])
    ap.add_argument("--slope", type=float, default=None)
    ap.add_argument("--intercept", type=float, default=None)
    ap.add_argument("--per-slice-slope", action="store_true")
    ap.add_argument("--bits-stored", type=int, default=0)
    ap.add_argument("--garbage-high-bits", action="store_true")
    ap.add_argument("--drop", type=int, default=-1)
    ap.add_argument("--duplicate", type=int, default=-1)
    ap.add_argument("--uid", default="")
    ap.add_argument("--modality", default="CT")
    ap.add_argument("--description", default="libisc test series")
    ap.add_argument("--compressed", action="store_true")
    ap.add_argument("--compressed-syntax", default=JPEG_LS_LOSSLESS)
    ap.add_argument("--multiframe", action="store_true",
                    help="one enhanced MR file, frames in shuffled order, geometry in functional groups")
    a = ap.parse_args()

    nx, ny, nz = (int(x) for x in a.dims.split(","))
    dtype = np.dtype(a.dtype).newbyteorder("<")
    vol = np.fromfile(a.raw, dtype=dtype)
    assert vol.size == nx * ny * nz, (vol.size, nx, ny, nz)
    vol = vol.reshape(nz, ny, nx)
    dc, dr, dz = floats(a.spacing, 3)
    iop = floats(a.orientation, 6)
    row, col = np.array(iop[:3]), np.array(iop[3:])
    normal = np.cross(row, col)
    origin = np.array(floats(a.origin, 3))
    step = np.array(floats(a.step, 3)) if a.step else dz * normal
    # With --uid the other UIDs derive from it, so that the files are the
    # same on every run (the fuzz seeds of tests/fuzz/make_seeds.py).
    series_uid = a.uid or generate_uid()
    study_uid = series_uid + ".1" if a.uid else generate_uid()
    frame_uid = series_uid + ".2" if a.uid else generate_uid()
    uids = (series_uid, study_uid, frame_uid)
    bits = dtype.itemsize * 8
    stored = a.bits_stored or bits
    os.makedirs(a.out, exist_ok=True)
    if a.multiframe:
        return write_multiframe(a, vol, dtype, iop, origin, step, dr, dc, dz, uids)
    rng = random.Random(1234)
    order = list(range(nz))
    rng.shuffle(order)  # file names in another order than the slices
    for k in range(nz):
        if k == a.drop:
            continue
        sop_uid = "%s.3.%d" % (series_uid, k) if a.uid else generate_uid()
        name = os.path.join(a.out, "IM%05d" % order[k])
        ds = new_file(a, name, CT_IMAGE, sop_uid, a.compressed_syntax if a.compressed else SYNTAX[a.syntax], uids,
                      a.modality)
        ds.InstanceNumber = order[k] + 1  # not the slice order either
        # A sequence before the image attributes, as scanners write them.
        item = Dataset()
        item.CodeValue = "T-D1100"
        item.CodingSchemeDesignator = "SRT"
        item.CodeMeaning = "Head"
        ds.AnatomicRegionSequence = [item]
        pos = origin + k * step
        if a.duplicate >= 0 and k == a.duplicate + 1:  # --duplicate K: slice K+1 at K's position
            pos = origin + a.duplicate * step
        ds.ImagePositionPatient = [ds_text(x) for x in pos]
        ds.ImageOrientationPatient = [ds_text(x) for x in iop]
        ds.PixelSpacing = [ds_text(dr), ds_text(dc)]
        ds.SliceThickness = ds_text(abs(dz))
        set_image_pixel(ds, nx, ny, dtype, stored)
        if a.slope is not None:
            ds.RescaleSlope = ds_text(a.slope * (1 + k if a.per_slice_slope else 1))
        if a.intercept is not None:
            ds.RescaleIntercept = ds_text(a.intercept)
        pixels = vol[k].copy()
        if a.garbage_high_bits and stored < bits:
            # Bits above BitsStored that are not the sign: overlay-like junk.
            u = pixels.view(np.dtype("u%d" % dtype.itemsize).newbyteorder("<"))
            mask = np.array(((1 << stored) - 1), dtype=u.dtype)
            junk = np.array(0x5 << stored, dtype=u.dtype) & ~mask
            u[...] = (u & mask) | junk
        if a.compressed:
            # Not a real stream of the syntax: the reader must refuse the
            # syntax, or the stream, naming the file.
            ds.PixelData = pydicom.encaps.encapsulate([pixels.tobytes()])
            ds["PixelData"].is_undefined_length = True
            ds["PixelData"].VR = "OB"
        else:
            set_native_pixels(ds, a, pixels, dtype)
        ds.save_as(name, write_like_original=False)
    return 0


def write_multiframe(a, vol, dtype, iop, origin, step, dr, dc, dz, uids):
    """PS3.3 C.7.6.16: one Enhanced MR Image file; per frame a PlanePositionSequence,
    shared PixelMeasures, PlaneOrientation and PixelValueTransformation."""
    enhanced_mr = "1.2.840.10008.5.1.4.1.1.4.1"
    nz, ny, nx = vol.shape
    order = list(range(nz))
    random.Random(99).shuffle(order)  # frame f holds slice order[f]
    sop_uid = uids[0] + ".3" if a.uid else generate_uid()
    ds = new_file(a, os.path.join(a.out, "ENHANCED"), enhanced_mr, sop_uid, SYNTAX[a.syntax], uids, "MR")
    ds.NumberOfFrames = nz
    set_image_pixel(ds, nx, ny, dtype, dtype.itemsize * 8)
    measures = Dataset()
    measures.PixelSpacing = [ds_text(dr), ds_text(dc)]
    measures.SliceThickness = ds_text(abs(dz))
    orientation = Dataset()
    orientation.ImageOrientationPatient = [ds_text(x) for x in iop]
    shared = Dataset()
    shared.PixelMeasuresSequence = [measures]
    shared.PlaneOrientationSequence = [orientation]
    if a.slope is not None or a.intercept is not None:
        transform = Dataset()
        transform.RescaleSlope = ds_text(a.slope if a.slope is not None else 1)
        transform.RescaleIntercept = ds_text(a.intercept if a.intercept is not None else 0)
        transform.RescaleType = "US"
        shared.PixelValueTransformationSequence = [transform]
    ds.SharedFunctionalGroupsSequence = [shared]
    per = []
    for f in range(nz):
        position = Dataset()
        position.ImagePositionPatient = [ds_text(x) for x in origin + order[f] * step]
        content = Dataset()
        content.InStackPositionNumber = order[f] + 1
        item = Dataset()
        item.PlanePositionSequence = [position]
        item.FrameContentSequence = [content]
        per.append(item)
    ds.PerFrameFunctionalGroupsSequence = per
    set_native_pixels(ds, a, np.stack([vol[order[f]] for f in range(nz)]), dtype)
    ds.save_as(ds.filename, write_like_original=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
