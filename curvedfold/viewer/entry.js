// The parts of three.js that curvedfold's viewer uses, bundled by build.sh into three.min.js.
export {
  AmbientLight, BufferAttribute, BufferGeometry, Color, DirectionalLight, DoubleSide, BackSide, FrontSide,
  Group, HemisphereLight, LineBasicMaterial, LineSegments, Mesh, MeshLambertMaterial, PerspectiveCamera,
  Scene, Sphere, Vector3, WebGLRenderer, Box3, CylinderGeometry, InstancedMesh, Matrix4, MeshBasicMaterial,
  Quaternion,
} from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
