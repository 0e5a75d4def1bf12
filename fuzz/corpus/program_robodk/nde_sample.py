# nde_sample: nde5d program for RoboDK, 12 targets; lengths mm, angles deg (TxyzRxyz: Rx * Ry * Rz)
import math

from robodk import robolink, robomath

RDK = robolink.Robolink()
robot = RDK.Item('', robolink.ITEM_TYPE_ROBOT)
if not robot.Valid():
    raise RuntimeError('nde5d: the RoboDK station has no robot')


def pose(x, y, z, rx, ry, rz):
    d = math.pi / 180.0
    return robomath.TxyzRxyz_2_Pose([x, y, z, rx * d, ry * d, rz * d])


robot.setPoseFrame(pose(800.000, -200.000, 50.000, 0.0000, 0.0000, 28.6479))
robot.setPoseTool(pose(0.000, 10.000, 150.000, 0.0000, 14.3239, 0.0000))
robot.setDO(7, 0)
robot.setSpeed(250.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(-1)
robot.MoveJ([0.0000, 0.0000, 0.0000, 0.0000, -90.0000, 0.0000])
robot.setSpeed(100.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.MoveL(pose(400.000, -50.000, 150.000, 180.0000, 0.0000, 0.0000))
robot.setSpeed(50.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.MoveL(pose(400.000, -50.000, 100.000, 180.0000, 0.0000, 0.0000))
robot.setDO(7, 1)
robot.setRounding(1.000)
robot.MoveL(pose(410.000, -50.000, 100.000, 180.0000, 0.0000, 0.0000))
robot.setRounding(-1)
robot.MoveL(pose(420.000, -50.000, 100.000, 180.0000, 0.0000, 0.0000))
robot.setDO(7, 0)
robot.setSpeed(100.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(5.000)
robot.MoveL(pose(420.000, -50.000, 150.000, 180.0000, 0.0000, 0.0000))
robot.setSpeed(250.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(10.000)
robot.MoveJ([5.7296, 11.4592, -5.7296, 0.0000, -74.4845, 5.7296])
robot.setSpeed(100.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(-1)
robot.MoveL(pose(420.250, 55.500, 150.000, -172.8287, 15.2009, 2.8198))
robot.setSpeed(50.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.MoveL(pose(420.250, 55.500, 100.125, -172.8287, 15.2009, 2.8198))
robot.setDO(7, 1)
robot.MoveL(pose(410.250, 55.500, 100.125, -172.8287, 15.2009, 2.8198))
robot.setDO(7, 0)
robot.setSpeed(100.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(5.000)
robot.MoveL(pose(410.250, 55.500, 150.000, -172.8287, 15.2009, 2.8198))
robot.setSpeed(250.000, 35.9817, 500.000, 80.2141)  # mm/s, deg/s, mm/s^2, deg/s^2
robot.setRounding(-1)
robot.MoveJ([0.0000, 0.0000, 0.0000, 0.0000, -90.0000, 0.0000])
