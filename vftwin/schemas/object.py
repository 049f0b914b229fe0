"""`object.json` (schema vftwin-object/1): a convex object, its named regions and its tasks."""


from typing import Annotated, Literal

from pydantic import Field

from vftwin.schemas.base import (
    FreeText,
    Friction,
    JsonMap,
    Kilograms,
    Label,
    Metres,
    Name,
    NonNegMetres,
    Point2,
    Point3,
    PositiveMetres,
    Record,
    Vector3,
    integer,
    number,
)

OBJECT_SCHEMA = "vftwin-object/1"
# Bounds that keep the geometry checks (a face against every vertex) fast on any file.
MAX_FACES = 1000
MAX_VERTICES = 1000  # of a face or a region polygon
MAX_ENTRIES = 10_000  # regions, tasks

# A file name inside the object folder: no folder part, no traversal.
FileName = Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$", max_length=128)]
CubicMetres = number("m^3", lo=0.0, hi=1000.0, lo_open=True)
Inertia = number("kg m^2", lo=-1e6, hi=1e6)


class BoxShape(Record):
    kind: Literal["box"]
    size: Annotated[list[PositiveMetres], Field(min_length=3, max_length=3,
                                                description="along x, y, z; unit: m")]
    round_edges: NonNegMetres | None = None
    note: FreeText | None = None


class PrismShape(Record):
    kind: Literal["prism"]
    cross_section: Annotated[list[Point2], Field(min_length=3)] | None = None
    height: PositiveMetres | None = None
    round_edges: NonNegMetres | None = None
    note: FreeText | None = None


class RegularPrismShape(Record):
    kind: Literal["regular_prism"]
    sides: integer(lo=3, hi=1000)  # type: ignore[valid-type]
    side: PositiveMetres
    height: PositiveMetres
    round_edges: NonNegMetres | None = None
    note: FreeText | None = None


class MeshShape(Record):
    kind: Literal["mesh"]
    source: FreeText | None = None
    points: integer(lo=0) | None = None  # type: ignore[valid-type]
    scale: number("", lo=0.0, hi=1e6, lo_open=True) | None = None  # type: ignore[valid-type]
    merge_tolerance: NonNegMetres | None = None
    min_face_area: number("fraction of the hull's area", lo=0.0, hi=1.0) | None = None  # type: ignore[valid-type]  # noqa: E501
    offset: Point3 | None = None
    note: FreeText | None = None


Shape = Annotated[BoxShape | PrismShape | RegularPrismShape | MeshShape,
                  Field(discriminator="kind",
                        description="how the object was made (informational; faces rule)")]


class FaceSpec(Record):
    normal: Annotated[Vector3, Field(description="outward unit normal, object frame")]
    vertices: Annotated[list[Point3], Field(min_length=3, max_length=MAX_VERTICES,
                                            description="counter-clockwise seen from outside; "
                                            "object frame, m")]


class RegionSpec(Record):
    face: Label
    polygon: Annotated[list[Point2], Field(min_length=3, max_length=MAX_VERTICES,
                                           description="convex, face frame, m")]


class StartGrasp(Record):
    left_face: Label
    right_face: Label | None = None
    distal: Annotated[Vector3, Field(description="palm-to-fingertip direction, object frame")]
    d_left: PositiveMetres
    d_right: PositiveMetres
    z: Metres


class TaskSpec(Record):
    start: StartGrasp
    goals: Annotated[list[Label], Field(min_length=1)]
    reference: JsonMap | None = Field(
        None, description="the authors' plan (free-form, informational)")


class ObjectFile(Record):
    schema_: Literal["vftwin-object/1"] = Field(alias="schema")
    name: Name
    description: FreeText = ""
    shape: Shape | None = None
    mass: Kilograms = 0.05
    volume: CubicMetres | None = None
    center_of_mass: Point3 | None = None
    inertia: Annotated[list[Annotated[list[Inertia], Field(min_length=3, max_length=3)]],
                       Field(min_length=3, max_length=3)] | None = None
    friction: Friction = 1.0
    mesh: FileName | None = None
    preview: FileName | None = None
    faces: Annotated[dict[Label, FaceSpec], Field(min_length=4, max_length=MAX_FACES)]
    regions: Annotated[dict[Label, RegionSpec], Field(max_length=MAX_ENTRIES)] = Field(
        default_factory=dict)
    tasks: Annotated[dict[Label, TaskSpec], Field(max_length=MAX_ENTRIES)] = Field(
        default_factory=dict)


__all__ = ["OBJECT_SCHEMA", "ObjectFile", "TaskSpec", "StartGrasp", "RegionSpec", "FaceSpec"]
