"""The seven genes of a CPFA/MPFA genome, from the one table sim_core/genes.json.

GENES is the table's list of genes in genome order (dicts with name, label, title,
description, unit, default, lower, upper, argos_attribute, argos_scale, argos_unit);
NAMES their names. shown(gene) gives the unit and scale a person reads a gene in: the
ARGoS unit where it differs (USV in degrees), else the simulator's.
"""
import json
import os

_HERE = os.path.dirname(os.path.abspath(__file__))
# In a checkout: sim_core/genes.json; installed: share/forage/genes.json.
TABLE = next(p for p in [os.path.join(os.path.dirname(_HERE), "sim_core", "genes.json"),
                         os.path.join(os.path.dirname(_HERE), "genes.json")]
             if os.path.isfile(p))

with open(TABLE, encoding="utf-8") as _f:
    GENES = json.load(_f)["genes"]
NAMES = [g["name"] for g in GENES]


def shown(gene):
    """(unit, scale): a value times scale is in unit."""
    if gene["argos_unit"]:
        return gene["argos_unit"], gene["argos_scale"]
    return gene["unit"], 1.0
