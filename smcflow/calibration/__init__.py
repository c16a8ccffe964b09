"""Calibration of the visco-friction model from squeeze-flow records (thesis §4.2–4.3).

Readers for Instron Bluehill 2/3 and Universal, Shimadzu Trapezium X batch, localized
(``;``/decimal comma, cp1252/cp1250) and mapped plain CSV exports; compliance and film
corrections; P0–P3 segmentation of full records; least-squares fit of the evolution-law model
((4.13) at constant speed) along each record's own speed, with uncertainties; plausibility checks;
the round trip record → card → closed form (``--check``); batch tables like Tables 4.2–4.6; derived
H·K, C0, k0/(η0K), G_f; the initial-stress regression of §4.2. Realistic synthetic press records
for tests: :mod:`smcflow.calibration.press_records`.
"""
from smcflow.calibration.batch import (BatchResult, BundleGeometry, batch_to_json, calibrate_files,
                                       card_from_batch, derived_parameters, format_table, summarize)
from smcflow.calibration.compliance import Compliance, compliance_from_record
from smcflow.calibration.fit import PARAMETERS, FlowFit, fit_flow_phase, model_stress, solve_flow_phase
from smcflow.calibration.initial_stress import InitialStressFit, initial_stress_regression
from smcflow.calibration.plausibility import Limits, check_plausible, implausibilities
from smcflow.calibration.records import COLUMN_NAMES, Record, parse_column_mapping, read_records
from smcflow.calibration.round_trip import RoundTrip, plot_round_trip, round_trip
from smcflow.calibration.samples_sheet import SampleInfo, read_samples_sheet
from smcflow.calibration.segmentation import Segments, segment
from smcflow.calibration.squeeze_test import FlowPhase, SqueezeTest, fit_flow, platen_gap, process_record
from smcflow.calibration.velocity import closing_velocity, flow_velocity, initial_velocity

__all__ = [
    "Record", "read_records", "parse_column_mapping", "COLUMN_NAMES",
    "Compliance", "compliance_from_record",
    "SampleInfo", "read_samples_sheet",
    "Segments", "segment", "closing_velocity", "initial_velocity", "flow_velocity",
    "Limits", "implausibilities", "check_plausible", "RoundTrip", "round_trip", "plot_round_trip",
    "FlowFit", "fit_flow_phase", "solve_flow_phase", "model_stress", "PARAMETERS",
    "FlowPhase", "fit_flow", "SqueezeTest", "process_record", "platen_gap",
    "BatchResult", "BundleGeometry", "calibrate_files", "summarize", "derived_parameters",
    "format_table", "batch_to_json", "card_from_batch",
    "InitialStressFit", "initial_stress_regression",
]
