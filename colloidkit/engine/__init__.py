"""The time loop: components assembled once, integrated with the monitors that stop or steer it.
"""
