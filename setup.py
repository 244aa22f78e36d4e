"""ament_python package set-up for auv_afhsmc."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'auv_afhsmc'
# the nodes, one executable each
NODES = ('plant', 'controller', 'trajectory', 'estimator', 'recorder', 'player')

console_scripts = [f'auv-afhsmc = {PACKAGE}.cli:main']
for _node in NODES:
    # `ros2 run auv_afhsmc <node>` finds lib/auv_afhsmc/<node> (setup.cfg script_dir);
    # the venv gets the same entry point as auv-afhsmc-<node>.
    console_scripts.append(f'{_node} = {PACKAGE}.ros.{_node}_node:main')
    console_scripts.append(f'auv-afhsmc-{_node} = {PACKAGE}.ros.{_node}_node:main')
# several vehicles' nodes in one process (bringup's fleets): `ros2 run auv_afhsmc container`
console_scripts += [f'container = {PACKAGE}.ros.container:main',
                    f'auv-afhsmc-container = {PACKAGE}.ros.container:main']

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/config/vehicles', glob('config/vehicles/*.yaml')),
        ('share/' + PACKAGE + '/config/studies', glob('config/studies/*.yaml')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='auv_afhsmc maintainers',
    maintainer_email='maintainers@auv-afhsmc.invalid',
    description='4-DOF under-actuated AUV simulator and AFHSMC controller (ROS 2 Jazzy).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={'console_scripts': console_scripts},
)
