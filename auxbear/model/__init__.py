"""The physical model around the kernel: the system's parameters (``system``), prescribed
bearing orbits (``actuation``), closed-loop laws and the supervisor (``control``), the
linearised contact-free rotor (``linear``), RK4 step limits (``stability``) and the unbalance
phase estimate (``estimate``). No integration happens here."""
