"""Calibration of the visco-friction model from squeeze-flow records (thesis §4.2–4.3).

Readers for Instron Bluehill 2/3 and Universal, Shimadzu Trapezium X batch, localized
(``;``/decimal comma, cp1252/cp1250) and mapped plain CSV exports; compliance and film
corrections; P0–P3 segmentation; least-squares fit of (4.13) with uncertainties; batch tables
like Tables 4.2–4.6; derived H·K, C0, k0/(η0K), G_f; the initial-stress regression of §4.2.
"""
from smcflow.calibration.compliance import Compliance, compliance_from_record
from smcflow.calibration.fit import PARAMETERS, FlowFit, fit_flow_phase, model_stress
from smcflow.calibration.records import COLUMN_NAMES, Record, parse_column_mapping, read_records
from smcflow.calibration.segmentation import Segments, segment
from smcflow.calibration.squeeze_test import SqueezeTest, platen_gap, process_record
from smcflow.calibration.velocity import closing_velocity

__all__ = [
    "Record", "read_records", "parse_column_mapping", "COLUMN_NAMES",
    "Compliance", "compliance_from_record",
    "Segments", "segment", "closing_velocity",
    "FlowFit", "fit_flow_phase", "model_stress", "PARAMETERS",
    "SqueezeTest", "process_record", "platen_gap",
]
