"""The averaged quantities every run reports (the keys of ``summary.json`` that carry an
uncertainty). Stresses in units 3 eps psi^2/a^2, rates in 1/time, viscosities in eta_s."""

#: Averages with an uncertainty, in the order summaries list them.
SUMMARY_KEYS = ("shear_rate", "shear_stress", "viscosity", "viscosity_hydrodynamic",
                "viscosity_electrostatic", "N1", "N2", "work_rate", "dissipation_rate",
                "energy_balance_error")
