"""Order specifications (kept for its importers): everything lives in order_spec.py."""

from rig_nodes.analysis.order_spec import (
                                           ALLOWED,
                                           DEFAULT_ORDERS,
                                           MAX_DENOMINATOR,
                                           MAX_NUMERATOR,
                                           MAX_ORDERS,
                                           SHAFTS,
                                           Order,
                                           coefficient_matrix,
                                           coincidence_ratios,
                                           coincident_pairs,
                                           parse_order,
                                           parse_orders,
                                           shafts_of,
)

MAX_HARMONIC = MAX_NUMERATOR

__all__ = ["ALLOWED", "DEFAULT_ORDERS", "MAX_DENOMINATOR", "MAX_HARMONIC", "MAX_NUMERATOR",
           "MAX_ORDERS", "SHAFTS", "Order", "coefficient_matrix", "coincidence_ratios",
           "coincident_pairs", "parse_order", "parse_orders", "shafts_of"]
