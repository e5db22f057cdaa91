"""Joint and torque enclosures of each step (eqs. 33-35)."""

from ampt_cli.joints.domains import JointDomains, encoder_error, joint_domains, torque_bound

__all__ = ["JointDomains", "encoder_error", "joint_domains", "torque_bound"]
