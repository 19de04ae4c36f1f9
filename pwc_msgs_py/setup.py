import os

from setuptools import setup

package_name = 'pwc_msgs_py'
here = os.path.dirname(os.path.abspath(__file__))


setup(
    name=package_name,
    version='0.1.0',
    packages=[package_name],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='PWC virtual leash developers',
    maintainer_email='pwc-leash@example.org',
    description=open(os.path.join(here, 'package.xml')).read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': []},
)
