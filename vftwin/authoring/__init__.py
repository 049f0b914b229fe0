"""Authoring: new catalog objects (meshes with Open3D), their regions and tasks, pictures.

Layer 4 (beside the planner and the twin): it imports the model and storage, never the CLI.
Open3D is imported only when a mesh or point cloud file is read.
"""
