"""A glTF document → the engine's scene: meshes at their t = 0 pose, materials with
8-bit textures, cameras, KHR_lights_punctual lights, and the clip that animates nodes.

Each node with a mesh becomes one engine mesh (its primitives merged, one material per
primitive). Double-sided materials get their faces twice, once reversed, because the
engine culls back faces. Vertex normals are the engine's own (every face in smoothing
group 1, split where glTF split its vertices), not the file's NORMAL accessor.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from demokit.errors import InputError
from demokit.formats import model
from demokit.formats.gltf_anim import INTERPOLATIONS, PATHS, Animation, Channel, NodeGraph
from demokit.formats.gltf_data import Document, read_uri
from demokit.formats.gltf_model import Y_UP_TO_Z_UP, ImportedScene, Lens, SceneClip, camera_frame, roll_for, unique_name
from demokit.formats.image import texture_from_bytes

#: Aspect ratio assumed for a perspective camera that gives none (the default 640×480).
DEFAULT_ASPECT = 4.0 / 3.0
#: Ambient light of imported scenes (glTF has none): unlit sides stay readable.
AMBIENT = 0.15
LIGHTS_EXT = "KHR_lights_punctual"
SUPPORTED_EXTENSIONS = {LIGHTS_EXT, "KHR_materials_emissive_strength", "KHR_texture_transform"}


def build_scene(doc: Document, animation: int | None = 0) -> ImportedScene:
    """The scene ``doc`` shows (its default scene), animated by animation number ``animation``."""
    g = doc.gltf
    missing = sorted(set(g.extensionsRequired or []) - SUPPORTED_EXTENSIONS)
    if missing:
        raise InputError(f"extensionsRequired: {', '.join(missing)} not supported")
    if g.skins:
        raise InputError(f"skins[0]: skinned meshes are not supported ({len(g.skins)} skins in the file)")
    graph = _graph(doc)
    anim = _animation(doc, animation, graph) if g.animations and animation is not None else None
    worlds0 = {n: Y_UP_TO_Z_UP @ m for n, m in graph.world(anim.overrides(0.0) if anim else {}).items()}
    scene = ImportedScene(ambient=np.full(3, AMBIENT))
    if g.animations and len(g.animations) > 1:
        scene.notes.append(f"{len(g.animations)} animations in the file; playing animations[{animation}]")
    materials = _materials(doc, scene)
    mesh_nodes, rest_inverse = [], []
    names: set[str] = set()
    for n in graph.order:
        node = g.nodes[n]
        if node.skin is not None:
            raise InputError(f"nodes[{n}].skin: skinned meshes are not supported")
        if node.mesh is None:
            continue
        mesh = _mesh(doc, node.mesh, worlds0[n], materials, scene.notes)
        mesh.name = unique_name(node.name or (g.meshes[node.mesh].name) or f"node{n}", names)
        if not len(mesh.faces):
            continue
        scene.meshes.append(mesh)
        mesh_nodes.append(n)
        rest_inverse.append(_inverse(worlds0[n], f"nodes[{n}]"))
    clip = SceneClip(graph, anim, mesh_nodes, rest_inverse)
    _cameras(doc, graph, worlds0, scene, clip)
    _lights(doc, graph, worlds0, scene)
    scene.clip = clip
    return scene


def _graph(doc: Document) -> NodeGraph:
    g = doc.gltf
    nodes = g.nodes or []
    if g.scenes:
        index = g.scene if g.scene is not None else 0
        roots = list(doc.item("scenes", index, "scene").nodes or [])
    else:
        children = {c for n in nodes for c in (n.children or [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    graph = NodeGraph({}, [])
    stack: list[tuple[int, int | None, str]] = [(r, None, "scenes.nodes") for r in reversed(roots)]
    while stack:
        n, parent, where = stack.pop()
        node = doc.item("nodes", n, where)
        if n in graph.parents:
            raise InputError(f"nodes[{n}]: appears twice in the node hierarchy (a cycle or a shared child)")
        graph.parents[n] = parent
        graph.order.append(n)
        _rest_pose(graph, n, node)
        stack.extend((c, n, f"nodes[{n}].children") for c in reversed(node.children or []))
    return graph


def _rest_pose(graph: NodeGraph, n: int, node: Any) -> None:
    where = f"nodes[{n}]"
    if node.matrix is not None and list(node.matrix) != [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]:
        graph.matrix[n] = _numbers(node.matrix, 16, f"{where}.matrix").reshape(4, 4).T
        return
    graph.translation[n] = _numbers(node.translation or [0, 0, 0], 3, f"{where}.translation")
    x, y, z, w = _numbers(node.rotation or [0, 0, 0, 1], 4, f"{where}.rotation")
    graph.rotation[n] = np.array([w, x, y, z])
    graph.scale[n] = _numbers(node.scale or [1, 1, 1], 3, f"{where}.scale")


def _numbers(values: Any, count: int, where: str) -> np.ndarray:
    try:
        out = np.array(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {values!r}, expected {count} numbers") from None
    if len(out) != count or not np.all(np.isfinite(out)):
        raise InputError(f"{where}: {values!r}, expected {count} finite numbers")
    return out


def _inverse(m: np.ndarray, where: str) -> np.ndarray:
    if abs(np.linalg.det(m[:3, :3])) < 1e-12:
        raise InputError(f"{where}: its transform is singular (a zero scale) at time 0; cannot place its mesh")
    return np.linalg.inv(m)


def _animation(doc: Document, index: int, graph: NodeGraph) -> Animation:
    anim = doc.item("animations", index, "animation")
    channels = []
    for c, ch in enumerate(anim.channels or []):
        where = f"animations[{index}].channels[{c}]"
        target = ch.target
        if target is None or target.node is None or target.node not in graph.parents:
            continue  # a node outside the shown scene, or an extension's target
        if target.path == "weights":
            raise InputError(f"{where}.target.path 'weights': morph target animation is not supported")
        if target.path not in PATHS:
            raise InputError(f"{where}.target.path {target.path!r}: expected one of {', '.join(PATHS)}")
        if target.node in graph.matrix:
            raise InputError(f"{where}: nodes[{target.node}] has a matrix; the spec allows animating TRS only")
        samplers = anim.samplers or []
        if not isinstance(ch.sampler, int) or not 0 <= ch.sampler < len(samplers):
            raise InputError(f"{where}.sampler: {ch.sampler!r} does not exist ({len(samplers)} samplers)")
        sampler = samplers[ch.sampler]
        sw = f"animations[{index}].samplers[{ch.sampler}]"
        interpolation = sampler.interpolation or "LINEAR"
        if interpolation not in INTERPOLATIONS:
            raise InputError(f"{sw}.interpolation {interpolation!r}: expected one of {', '.join(INTERPOLATIONS)}")
        times = doc.accessor(sampler.input, f"{sw}.input", ("SCALAR",)).reshape(-1)
        width = PATHS[target.path]
        values = doc.accessor(sampler.output, f"{sw}.output", (("VEC4",) if width == 4 else ("VEC3",)))
        per_key = 3 if interpolation == "CUBICSPLINE" else 1
        if not len(times) or len(values) != per_key * len(times):
            raise InputError(f"{sw}: {len(values)} output values for {len(times)} key times, expected {per_key}×")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0) or not np.all(np.isfinite(values)):
            raise InputError(f"{sw}.input: key times must be finite and increasing, values finite")
        if width == 4:
            values = values[:, [3, 0, 1, 2]]  # (x, y, z, w) → (w, x, y, z)
        channels.append(Channel(target.node, target.path, interpolation, times, values))
    return Animation(anim.name or f"animation{index}", channels)


def _materials(doc: Document, scene: ImportedScene) -> list[str]:
    """Material names by glTF index (made unique), with their textures in ``scene.textures``."""
    names: list[str] = []
    taken: set[str] = set()
    for i, mat in enumerate(doc.gltf.materials or []):
        name = unique_name(mat.name or f"material{i}", taken)
        names.append(name)
        pbr = mat.pbrMetallicRoughness
        factor = _numbers(pbr.baseColorFactor if pbr and pbr.baseColorFactor else [1, 1, 1, 1], 4, "")
        tex_info = pbr.baseColorTexture if pbr else None
        if tex_info is not None and tex_info.texCoord not in (None, 0):
            scene.notes.append(
                f"materials[{i}]: base colour texture uses TEXCOORD_{tex_info.texCoord}; TEXCOORD_0 used"
            )
        if mat.alphaMode not in (None, "OPAQUE"):
            scene.notes.append(f"materials[{i}]: alphaMode {mat.alphaMode} drawn opaque")
        if tex_info is not None and tex_info.index is not None:
            pixels, palette = _texture(doc, tex_info.index, f"materials[{i}].pbrMetallicRoughness.baseColorTexture")
        else:
            pixels, palette = np.zeros((256, 256), np.uint8), np.full((256, 3), 255, np.uint8)
        tinted = np.clip(np.rint(palette * np.clip(factor[:3], 0, 1)), 0, 255).astype(np.uint8)
        scene.textures[name] = (pixels, tinted)
    return names


def _texture(doc: Document, index: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    tex = doc.item("textures", index, f"{where}.index")
    image = doc.item("images", tex.source, f"textures[{index}].source")
    at = f"images[{tex.source}]"
    if image.uri is not None:
        data, hint = read_uri(image.uri, at, doc.resolve), image.uri.split(";")[0].split("/")[-1]
    elif image.bufferView is not None:
        data, _ = doc.view_bytes(image.bufferView, f"{at}.bufferView")
        hint = (image.mimeType or "image/png").split("/")[-1]
    else:
        raise InputError(f"{at}: neither uri nor bufferView")
    try:
        return texture_from_bytes(data, "x." + hint.rsplit(".", 1)[-1].lower())
    except InputError as e:
        raise InputError(f"{at}: {e.message}") from None


def _mesh(doc: Document, index: int, world: np.ndarray, materials: list[str], notes: list[str]) -> model.Mesh:
    gm = doc.item("meshes", index, "node.mesh")
    verts, uvs, faces, face_mat = [], [], [], []
    base = 0
    for p, prim in enumerate(gm.primitives or []):
        where = f"meshes[{index}].primitives[{p}]"
        if prim.targets:
            raise InputError(f"{where}.targets: morph targets are not supported")
        mode = 4 if prim.mode is None else prim.mode
        if mode not in (4, 5, 6):
            notes.append(f"{where}: mode {mode} (points or lines) skipped; only triangles are drawn")
            continue
        position, texcoord = _attribute(prim, "POSITION"), _attribute(prim, "TEXCOORD_0")
        if position is None:
            raise InputError(f"{where}.attributes: no POSITION")
        pos = doc.accessor(position, f"{where}.attributes.POSITION", ("VEC3",))
        bad = np.nonzero(~np.all(np.isfinite(pos), axis=1))[0]
        if len(bad):
            raise InputError(
                f"accessors[{position}] ({where}.attributes.POSITION): vertex {bad[0]} is {pos[bad[0]].tolist()}, "
                "expected finite numbers"
            )
        if texcoord is not None:
            uv = doc.accessor(texcoord, f"{where}.attributes.TEXCOORD_0", ("VEC2",))
            if len(uv) != len(pos):
                raise InputError(f"{where}.attributes.TEXCOORD_0: {len(uv)} values for {len(pos)} positions")
            uv = _texture_transform(doc, prim.material, np.nan_to_num(uv))
        else:
            uv = np.zeros((len(pos), 2))
        tris = _triangles(doc, prim, mode, len(pos), where)
        mat = -1
        if prim.material is not None:
            doc.item("materials", prim.material, f"{where}.material")
            mat = prim.material
            if doc.gltf.materials[mat].doubleSided:
                tris = np.concatenate([tris, tris[:, ::-1]])
        verts.append(pos)
        uvs.append(uv)
        faces.append(tris + base)
        face_mat.append(np.full(len(tris), mat, np.int32))
        base += len(pos)
    if not verts:
        return model.Mesh(gm.name or f"mesh{index}", np.zeros((0, 3)), np.zeros((0, 3), np.int32))
    local = np.concatenate(verts)
    world_v = local @ world[:3, :3].T + world[:3, 3]
    tri_all = np.concatenate(faces)
    if np.linalg.det(world[:3, :3]) < 0:
        tri_all = tri_all[:, ::-1]  # a mirroring node reverses the winding (glTF spec, "Transformations")
    uv_all = np.concatenate(uvs)
    uv_all[:, 1] = 1.0 - uv_all[:, 1]  # glTF's V = 0 is the image's top; the engine's is the bottom
    fm = np.concatenate(face_mat)
    used = sorted(set(fm.tolist()) - {-1})
    remap = {m: k for k, m in enumerate(used)}
    return model.Mesh(
        gm.name or f"mesh{index}",
        world_v,
        np.ascontiguousarray(tri_all, dtype=np.int32),
        uv=uv_all,
        materials=[materials[m] for m in used],
        face_material=np.array([remap.get(m, -1) for m in fm.tolist()], np.int32),
        smoothing=np.ones(len(fm), np.uint32),
    )


def _texture_transform(doc: Document, material: Any, uv: np.ndarray) -> np.ndarray:
    """TEXCOORD_0 through the base colour texture's KHR_texture_transform, if it has one:
    ``uv' = T(offset) · R(rotation) · S(scale) · uv`` as the extension defines it."""
    if not isinstance(material, int) or not 0 <= material < len(doc.gltf.materials or []):
        return uv
    pbr = doc.gltf.materials[material].pbrMetallicRoughness
    info = pbr.baseColorTexture if pbr else None
    spec = ((info.extensions or {}) if info else {}).get("KHR_texture_transform")
    if not isinstance(spec, dict):
        return uv
    where = f"materials[{material}].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform"
    offset = _numbers(spec.get("offset", [0, 0]), 2, f"{where}.offset")
    (angle,) = _numbers([spec.get("rotation", 0.0)], 1, f"{where}.rotation")
    scale = _numbers(spec.get("scale", [1, 1]), 2, f"{where}.scale")
    c, s = math.cos(angle), math.sin(angle)
    scaled = uv * scale
    # The extension's GLSL builds R column by column: u' = c·u − s·v, v' = s·u + c·v.
    return np.column_stack([c * scaled[:, 0] - s * scaled[:, 1], s * scaled[:, 0] + c * scaled[:, 1]]) + offset


def _attribute(prim: Any, name: str) -> Any:
    """An accessor index from ``attributes`` (pygltflib leaves odd ones as a plain dict)."""
    attrs = prim.attributes
    return attrs.get(name) if isinstance(attrs, dict) else getattr(attrs, name, None)


def _triangles(doc: Document, prim: Any, mode: int, count: int, where: str) -> np.ndarray:
    """(M, 3) vertex indices of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive."""
    if prim.indices is not None:
        raw = doc.accessor(prim.indices, f"{where}.indices", ("SCALAR",)).reshape(-1)
        acc = doc.gltf.accessors[prim.indices]
        if acc.componentType not in (5121, 5123, 5125):
            raise InputError(f"accessors[{prim.indices}] ({where}.indices): componentType must be unsigned")
        if len(raw) and raw.max() >= count:
            i = int(np.argmax(raw))
            raise InputError(
                f"accessors[{prim.indices}] ({where}.indices): index {int(raw[i])} at position {i} is past "
                f"the vertex count {count}"
            )
        idx = raw.astype(np.int64)
    else:
        idx = np.arange(count, dtype=np.int64)
    if mode == 4:
        return idx[: len(idx) // 3 * 3].reshape(-1, 3)
    n = len(idx) - 2
    if n <= 0:
        return np.zeros((0, 3), np.int64)
    k = np.arange(n)
    if mode == 6:
        return np.stack([np.full(n, idx[0]), idx[k + 1], idx[k + 2]], axis=1)
    even = k % 2 == 0
    return np.stack([idx[k], np.where(even, idx[k + 1], idx[k + 2]), np.where(even, idx[k + 2], idx[k + 1])], axis=1)


def _cameras(doc: Document, graph: NodeGraph, worlds: dict, scene: ImportedScene, clip: SceneClip) -> None:
    taken: set[str] = set()
    radius = _radius(scene)
    for n in graph.order:
        node = doc.gltf.nodes[n]
        if node.camera is None:
            continue
        cam = doc.item("cameras", node.camera, f"nodes[{n}].camera")
        lens = _lens(cam, f"cameras[{node.camera}]", radius)
        position, forward, up = camera_frame(worlds[n])
        position = position - forward * lens.back
        distance = max(lens.back, 1.0)
        name = unique_name(cam.name or node.name or f"camera{node.camera}", taken)
        roll = roll_for(forward, up)
        scene.cameras.append(
            model.Camera(name, position, position + forward * distance, roll, model.fov_to_lens(lens.fov))
        )
        if clip.camera_node is None:
            clip.camera_node, clip.lens = n, lens


def _lens(cam: Any, where: str, radius: float) -> Lens:
    """Perspective: yfov and aspect → horizontal fov. Orthographic: a distant telephoto
    (as the engine shows 3D Studio's orthographic views) ``2·xmag`` across."""
    if cam.type == "perspective" and cam.perspective is not None:
        p = cam.perspective
        yfov = p.yfov
        if not isinstance(yfov, int | float) or not 0 < yfov < math.pi:
            raise InputError(f"{where}.perspective.yfov: {yfov!r}, expected radians in (0, π)")
        aspect = p.aspectRatio if isinstance(p.aspectRatio, int | float) and p.aspectRatio > 0 else DEFAULT_ASPECT
        fov = math.degrees(2.0 * math.atan(math.tan(yfov / 2.0) * aspect))
        near = p.znear if isinstance(p.znear, int | float) and p.znear > 0 else 0.01
        far = p.zfar if isinstance(p.zfar, int | float) and p.zfar > near else 1e9
        return Lens(min(fov, 170.0), near, far)
    if cam.type == "orthographic" and cam.orthographic is not None:
        xmag = abs(cam.orthographic.xmag or 1.0)
        distance = max(radius, xmag) * 100.0
        return Lens(math.degrees(2.0 * math.atan(xmag / distance)), distance / 100.0, 1e9, back=distance)
    raise InputError(f"{where}.type: {cam.type!r}, expected 'perspective' or 'orthographic'")


def _radius(scene: ImportedScene) -> float:
    pts = [m.vertices for m in scene.meshes if len(m.vertices)]
    if not pts:
        return 1.0
    allp = np.concatenate(pts)
    return max(float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0))) / 2.0, 1e-3)


def _lights(doc: Document, graph: NodeGraph, worlds: dict, scene: ImportedScene) -> None:
    ext = (doc.gltf.extensions or {}).get(LIGHTS_EXT) or {}
    lights = ext.get("lights") or []
    radius = _radius(scene)
    taken: set[str] = set()
    for n in graph.order:
        ref = ((doc.gltf.nodes[n].extensions or {}).get(LIGHTS_EXT) or {}).get("light")
        if ref is None:
            continue
        if not isinstance(ref, int) or not 0 <= ref < len(lights):
            raise InputError(f"nodes[{n}].extensions.{LIGHTS_EXT}.light: {ref!r} does not exist ({len(lights)} lights)")
        spec = lights[ref] if isinstance(lights[ref], dict) else {}
        where = f"extensions.{LIGHTS_EXT}.lights[{ref}]"
        colour = np.clip(_numbers(spec.get("color", [1, 1, 1]), 3, f"{where}.color"), 0.0, 1.0)
        position, forward, _ = camera_frame(worlds[n])
        name = unique_name(spec.get("name") or doc.gltf.nodes[n].name or f"light{ref}", taken)
        kind = spec.get("type")
        if kind == "directional":
            scene.lights.append(model.Light(name, position - forward * radius * 1000.0, colour))
        elif kind == "point":
            scene.lights.append(model.Light(name, position, colour))
        elif kind == "spot":
            cone = spec.get("spot") or {}
            inner, outer = _numbers(
                [cone.get("innerConeAngle", 0.0), cone.get("outerConeAngle", math.pi / 4)], 2, f"{where}.spot"
            )
            scene.lights.append(
                model.Light(
                    name, position, colour, position + forward, math.degrees(2 * inner), math.degrees(2 * outer)
                )
            )
        else:
            raise InputError(f"{where}.type: {kind!r}, expected directional, point or spot")
