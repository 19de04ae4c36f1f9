import os
from glob import glob

from setuptools import setup

package_name = 'pwc_autopilot_ros'
here = os.path.dirname(os.path.abspath(__file__))


def repo_files(pattern):
    """Files of the repository's shared folders (config/, launch/), relative to this package."""
    return [os.path.relpath(p, here) for p in sorted(glob(os.path.join(here, '..', pattern)))]


setup(
    name=package_name,
    version='0.1.0',
    packages=[package_name],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', repo_files('config/*.yaml')),
        ('share/' + package_name + '/config/scenarios', repo_files('config/scenarios/*.yaml')),
        ('share/' + package_name + '/launch', [os.path.relpath(p, here) for p in sorted(glob(os.path.join(here, 'launch', '*.py')))]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PWC virtual leash developers',
    maintainer_email='pwc-leash@example.org',
    description=open(os.path.join(here, 'package.xml')).read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': ['lead_ingest = pwc_autopilot_ros.lead_ingest_node:main', 'reference_generator = pwc_autopilot_ros.reference_generator_node:main', 'surge_controller = pwc_autopilot_ros.surge_controller_node:main', 'heading_controller = pwc_autopilot_ros.heading_controller_node:main', 'mavlink_bridge = pwc_autopilot_ros.mavlink_bridge_node:main', 'lead_wire = pwc_autopilot_ros.lead_wire_node:main']},
)
