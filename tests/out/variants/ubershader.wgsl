const R_FLOOR: f32 = 1e-4;

const STANDARD_ENERGY: array<f32, 1024> = array<f32, 1024>(
    0.977483571, 0.891580164, 0.972583473, 0.994654238, 0.998403430, 0.999374926, 0.999701321, 0.999840796, 0.999916613, 0.999951661, 0.999964118, 0.999981582, 0.999984980, 0.999989450, 0.999998033, 0.999998629, 0.999998927, 0.999999225, 0.999999523, 0.999999881, 1.000000358, 1.000001192, 1.000002384, 1.000005364, 1.000005603, 1.000005722, 1.000005841, 1.000005960, 1.000006080, 1.000006199, 1.000006199, 1.000006318,
    0.994430244, 0.948231161, 0.891452968, 0.930185795, 0.970383108, 0.987524092, 0.994153261, 0.996944368, 0.998258889, 0.998934150, 0.999308765, 0.999532759, 0.999678254, 0.999765337, 0.999827027, 0.999872983, 0.999903142, 0.999922156, 0.999940872, 0.999952912, 0.999958873, 0.999970198, 0.999976754, 0.999978006, 0.999979675, 0.999982417, 0.999992013, 0.999991536, 0.999990284, 0.999988198, 0.999984026, 0.999968648,
    0.997546554, 0.975501001, 0.920445740, 0.891447127, 0.911610782, 0.945518076, 0.969619632, 0.983049512, 0.990145087, 0.993969738, 0.996126950, 0.997406304, 0.998196423, 0.998704255, 0.999044836, 0.999277771, 0.999450386, 0.999565482, 0.999651432, 0.999718249, 0.999770284, 0.999796689, 0.999829352, 0.999843240, 0.999859333, 0.999853015, 0.999881506, 0.999889493, 0.999900281, 0.999923348, 0.999925554, 0.999968171,
    0.998626947, 0.986012042, 0.949119925, 0.908727586, 0.891412377, 0.903233230, 0.928464651, 0.952171266, 0.969193041, 0.980135679, 0.986928105, 0.991154730, 0.993834138, 0.995578408, 0.996743143, 0.997538567, 0.998095751, 0.998491049, 0.998769820, 0.998944879, 0.999116004, 0.999264300, 0.999378383, 0.999470592, 0.999537766, 0.999592304, 0.999644876, 0.999689579, 0.999704361, 0.999716461, 0.999735296, 0.999666929,
    0.999123693, 0.990993857, 0.965858936, 0.931917429, 0.902854860, 0.891287684, 0.898827910, 0.917460680, 0.938118041, 0.955676258, 0.968789458, 0.977985024, 0.984268367, 0.988540471, 0.991453767, 0.993435800, 0.994867921, 0.995969653, 0.996778667, 0.997387290, 0.997847319, 0.998203397, 0.998474240, 0.998689115, 0.998845160, 0.998951137, 0.999057174, 0.999165356, 0.999250293, 0.999307454, 0.999344409, 0.999398649,
    0.999391437, 0.993714213, 0.975714087, 0.949224889, 0.920852542, 0.899324179, 0.890942872, 0.896010697, 0.909993708, 0.927247763, 0.943687260, 0.957380056, 0.967928052, 0.975737214, 0.981649339, 0.985952318, 0.989094317, 0.991405308, 0.993119597, 0.994400442, 0.995364487, 0.996083736, 0.996618032, 0.997110009, 0.997501552, 0.997809947, 0.998030066, 0.998209894, 0.998394370, 0.998516083, 0.998649120, 0.998632193,
    0.999550819, 0.995344102, 0.981827617, 0.961080849, 0.936482072, 0.913174093, 0.896598756, 0.890084267, 0.893524528, 0.904134512, 0.918254554, 0.932886839, 0.946522772, 0.957960486, 0.967089474, 0.974172652, 0.979582608, 0.983679712, 0.986760676, 0.989081323, 0.990988076, 0.992462575, 0.993604183, 0.994469762, 0.995153964, 0.995762825, 0.996234179, 0.996577561, 0.996931255, 0.997164130, 0.997396529, 0.997520506,
    0.999651670, 0.996380210, 0.985787392, 0.969146669, 0.948337436, 0.926370621, 0.907008529, 0.893670082, 0.888205647, 0.890433013, 0.898868024, 0.911039591, 0.924322724, 0.937097907, 0.948448241, 0.958009720, 0.965777397, 0.972060680, 0.977149487, 0.981142342, 0.984250247, 0.986647844, 0.988656640, 0.990247965, 0.991468668, 0.992503405, 0.993343472, 0.994003594, 0.994577527, 0.995055974, 0.995438635, 0.995852828,
    0.999717891, 0.997062027, 0.988421798, 0.974661589, 0.956924438, 0.937054574, 0.917538285, 0.901089132, 0.889980793, 0.885727823, 0.887887418, 0.894842207, 0.904897511, 0.916377366, 0.927946150, 0.938829303, 0.948681712, 0.957074106, 0.964026928, 0.969713449, 0.974484205, 0.978303552, 0.981337368, 0.983897448, 0.985921919, 0.987597048, 0.988957167, 0.990098357, 0.991017103, 0.991791248, 0.992469788, 0.993016064,
    0.999761939, 0.997516870, 0.990192473, 0.978432655, 0.963003337, 0.945121586, 0.926482022, 0.909147739, 0.895492554, 0.886896908, 0.883387148, 0.884760320, 0.890160322, 0.898423970, 0.908573508, 0.919285417, 0.929638743, 0.939157426, 0.947793245, 0.955228031, 0.961493075, 0.966870129, 0.971282363, 0.974984050, 0.978026748, 0.980576634, 0.982653081, 0.984417975, 0.985888243, 0.987103760, 0.988151550, 0.989032447,
    0.999791026, 0.997817874, 0.991371095, 0.980975389, 0.967204511, 0.950948477, 0.933468401, 0.916501820, 0.902110755, 0.890610814, 0.882939935, 0.879520833, 0.880276382, 0.884885967, 0.892048299, 0.900781333, 0.910396218, 0.920153618, 0.929391563, 0.937988639, 0.945648074, 0.952376127, 0.958196223, 0.963181853, 0.967392385, 0.970994949, 0.974023163, 0.976576030, 0.978735447, 0.980553865, 0.982105851, 0.983480990,
    0.999809504, 0.998008907, 0.992123902, 0.982621014, 0.969985902, 0.954959631, 0.938632190, 0.922851205, 0.908023059, 0.894882679, 0.884441018, 0.877481163, 0.874592781, 0.875144958, 0.878675640, 0.884779751, 0.892488658, 0.901102304, 0.910158396, 0.918986976, 0.927446544, 0.935175657, 0.942178845, 0.948387742, 0.953807056, 0.958518386, 0.962595165, 0.966101408, 0.969124138, 0.971693456, 0.973917365, 0.975799143,
    0.999819934, 0.998117447, 0.992556810, 0.983586609, 0.971671700, 0.957523823, 0.942357957, 0.927510679, 0.912604928, 0.898595333, 0.886475503, 0.877355635, 0.871228993, 0.868216157, 0.868483961, 0.871373057, 0.876492798, 0.883238912, 0.891015828, 0.899312556, 0.907729387, 0.915877521, 0.923608124, 0.930749655, 0.937225640, 0.943024874, 0.948165536, 0.952684164, 0.956655562, 0.960112095, 0.963114560, 0.965683579,
    0.999824107, 0.998161793, 0.992739677, 0.984019518, 0.972494543, 0.958948612, 0.944988310, 0.930529296, 0.915660739, 0.901224673, 0.888374090, 0.877513051, 0.868936777, 0.863296330, 0.860397041, 0.860264897, 0.862533867, 0.866864324, 0.872704089, 0.879693568, 0.887311757, 0.895187676, 0.903042316, 0.910642743, 0.917817950, 0.924472332, 0.930568457, 0.936065793, 0.941002011, 0.945392072, 0.949283302, 0.952728689,
    0.999823272, 0.998153925, 0.992720187, 0.984022737, 0.972625911, 0.959508061, 0.946324170, 0.932059109, 0.917210758, 0.902672350, 0.889327288, 0.877157331, 0.867014647, 0.859088540, 0.853658140, 0.850727916, 0.850261390, 0.851930082, 0.855519831, 0.860608757, 0.866802931, 0.873741388, 0.881097913, 0.888590455, 0.895989716, 0.903119087, 0.909871995, 0.916162312, 0.921961784, 0.927258790, 0.932046533, 0.936382771,
    0.999818206, 0.998102367, 0.992532253, 0.983670831, 0.972197294, 0.959557235, 0.946545720, 0.932271719, 0.917387009, 0.902963877, 0.888978779, 0.876003504, 0.864582837, 0.854924679, 0.847384214, 0.842097759, 0.839029491, 0.838179350, 0.839328885, 0.842212975, 0.846539259, 0.851995468, 0.858269036, 0.865067899, 0.872139215, 0.879278958, 0.886294007, 0.893062592, 0.899495780, 0.905525684, 0.911122382, 0.916286290,
    0.999809444, 0.998013377, 0.992200434, 0.983019471, 0.971314788, 0.959016502, 0.945803940, 0.931335390, 0.916449308, 0.901824176, 0.887313008, 0.873780131, 0.861223161, 0.850257277, 0.840984225, 0.833615780, 0.828332782, 0.825097263, 0.823835433, 0.824405313, 0.826606214, 0.830197453, 0.834919810, 0.840527296, 0.846742630, 0.853358686, 0.860159695, 0.866981804, 0.873687267, 0.880176842, 0.886364281, 0.892212212,
    0.999797523, 0.997891426, 0.991743147, 0.982111752, 0.970072389, 0.957842231, 0.944225669, 0.929413795, 0.914499402, 0.899365544, 0.884520829, 0.870218873, 0.856882751, 0.844671071, 0.833937764, 0.824877024, 0.817601442, 0.812192082, 0.808656931, 0.806935370, 0.806908965, 0.808420300, 0.811286628, 0.815266311, 0.820169985, 0.825765789, 0.831852496, 0.838247061, 0.844793499, 0.851354957, 0.857811391, 0.864096940,
    0.999782681, 0.997739911, 0.991174400, 0.980982125, 0.968572438, 0.956111670, 0.941919386, 0.926685929, 0.911443472, 0.895753145, 0.880443275, 0.865473032, 0.851240993, 0.838038862, 0.826033831, 0.815434694, 0.806403100, 0.799045324, 0.793411434, 0.789497197, 0.787257552, 0.786611736, 0.787400961, 0.789496601, 0.792711377, 0.796864033, 0.801771522, 0.807265580, 0.813171506, 0.819344401, 0.825653136, 0.831993163,
    0.999765217, 0.997561455, 0.990505636, 0.979659557, 0.966995001, 0.953888595, 0.938981175, 0.923384011, 0.907410979, 0.891240001, 0.875152469, 0.859517634, 0.844453037, 0.830211520, 0.817014158, 0.805043817, 0.794447064, 0.785332084, 0.777770042, 0.771797478, 0.767434180, 0.764605761, 0.763265491, 0.763295174, 0.764571309, 0.766953528, 0.770300388, 0.774449706, 0.779250324, 0.784565628, 0.790249288, 0.796168506,
    0.999745309, 0.997358203, 0.989745855, 0.978169262, 0.965183854, 0.951227486, 0.935501933, 0.919358790, 0.902538002, 0.885721564, 0.868888795, 0.852365375, 0.836420357, 0.821195245, 0.806870222, 0.793608129, 0.781553388, 0.770827055, 0.761485338, 0.753605008, 0.747201502, 0.742279291, 0.738793612, 0.736688793, 0.735881507, 0.736278713, 0.737760246, 0.740212679, 0.743503213, 0.747504830, 0.752096832, 0.757164240,
    0.999723077, 0.997131884, 0.988902688, 0.976534486, 0.963096678, 0.948175669, 0.931581080, 0.914667368, 0.897024512, 0.879289746, 0.861638904, 0.844240189, 0.827314258, 0.811044276, 0.795585990, 0.781075418, 0.767637730, 0.755397081, 0.744396985, 0.734732509, 0.726419449, 0.719479620, 0.713909268, 0.709676802, 0.706731379, 0.705018580, 0.704452217, 0.704948187, 0.706404448, 0.708721101, 0.711794078, 0.715528727,
    0.999698699, 0.996883988, 0.987982750, 0.974778295, 0.960757434, 0.944775939, 0.927382708, 0.909392118, 0.890891254, 0.872132957, 0.853467882, 0.835080385, 0.817126930, 0.799774885, 0.783182621, 0.767446637, 0.752674282, 0.738989592, 0.726432621, 0.715079248, 0.704971313, 0.696127832, 0.688560665, 0.682258487, 0.677196264, 0.673337102, 0.670630336, 0.669016182, 0.668421865, 0.668776274, 0.669994175, 0.671984434,
    0.999672294, 0.996615529, 0.986991763, 0.972925723, 0.958187819, 0.941069007, 0.922799349, 0.903619707, 0.884105146, 0.864331961, 0.844591916, 0.825104892, 0.806041360, 0.787544131, 0.769745231, 0.752780497, 0.736697197, 0.721614599, 0.707575440, 0.694634676, 0.682832658, 0.672194183, 0.662734210, 0.654453456, 0.647341251, 0.641374111, 0.636525095, 0.632748663, 0.630000591, 0.628225148, 0.627363384, 0.627336502,
    0.999643981, 0.996327698, 0.985934794, 0.971008658, 0.955407083, 0.937095940, 0.917820454, 0.897483230, 0.876763880, 0.855853081, 0.834963441, 0.814308882, 0.794070661, 0.774407327, 0.755391955, 0.737165928, 0.719781101, 0.703331947, 0.687859833, 0.673407555, 0.660011292, 0.647692084, 0.636458039, 0.626314998, 0.617262006, 0.609280825, 0.602353573, 0.596450984, 0.591544271, 0.587590516, 0.584550560, 0.582380056,
    0.999613822, 0.996021390, 0.984816968, 0.969098091, 0.952432811, 0.932902992, 0.912489355, 0.891012430, 0.869017959, 0.846846759, 0.824734390, 0.802863479, 0.781387925, 0.760461092, 0.740211964, 0.720710039, 0.702029347, 0.684238017, 0.667382061, 0.651490867, 0.636583507, 0.622687399, 0.609801590, 0.597930729, 0.587067664, 0.577205479, 0.568324149, 0.560405612, 0.553422451, 0.547348320, 0.542152166, 0.537805855,
    0.999581873, 0.995697320, 0.983642697, 0.967206657, 0.949281812, 0.928571224, 0.906850994, 0.884138227, 0.860871792, 0.837398767, 0.813968360, 0.790782809, 0.768045604, 0.745840311, 0.724314153, 0.703527808, 0.683556616, 0.664453268, 0.646251380, 0.628976882, 0.612654150, 0.597284794, 0.582870901, 0.569408953, 0.556894362, 0.545310259, 0.534639478, 0.524866283, 0.515966415, 0.507916689, 0.500687957, 0.494257182,
    0.999548137, 0.995356381, 0.982416034, 0.965207517, 0.945970237, 0.924131632, 0.900954723, 0.876917720, 0.852306783, 0.827474833, 0.802703559, 0.778218269, 0.754131258, 0.730639219, 0.707811952, 0.685738564, 0.664484799, 0.644091368, 0.624592781, 0.606010139, 0.588350236, 0.571614265, 0.555797517, 0.540895224, 0.526888490, 0.513763368, 0.501498759, 0.490073919, 0.479464591, 0.469648033, 0.460596263, 0.452271789,
    0.999512732, 0.994999051, 0.981141448, 0.963107049, 0.942513645, 0.919475973, 0.894878149, 0.869419277, 0.843414009, 0.817220569, 0.791068673, 0.765177667, 0.739771724, 0.714947104, 0.690815568, 0.667461455, 0.644940197, 0.623292565, 0.602552414, 0.582725406, 0.563816249, 0.545822144, 0.528733909, 0.512535810, 0.497210354, 0.482735872, 0.469086081, 0.456237257, 0.444161564, 0.432834059, 0.422226310, 0.412319124,
    0.999475718, 0.994626164, 0.979822814, 0.960911572, 0.938928068, 0.914625347, 0.888669491, 0.861754417, 0.834304333, 0.806639850, 0.779048324, 0.751798093, 0.725018740, 0.698858976, 0.673431218, 0.648810565, 0.625049174, 0.602197349, 0.580265045, 0.559266508, 0.539202511, 0.520061314, 0.501833558, 0.484495133, 0.468022734, 0.452393234, 0.437575459, 0.423541427, 0.410260826, 0.397703826, 0.385838628, 0.374622315,
    0.999437094, 0.994238138, 0.978464544, 0.958627164, 0.935230553, 0.909600556, 0.882234395, 0.853848100, 0.824900448, 0.795762956, 0.766773939, 0.738099992, 0.709946036, 0.682464838, 0.655758142, 0.629894912, 0.604937911, 0.580919504, 0.557864904, 0.535777748, 0.514657021, 0.494485050, 0.475248337, 0.456923783, 0.439480245, 0.422891349, 0.407124907, 0.392145813, 0.377923131, 0.364421159, 0.351609290, 0.339456141,
    0.999396980, 0.993835509, 0.977070749, 0.956259072, 0.931440353, 0.904423237, 0.875603616, 0.845715821, 0.815269709, 0.784702837, 0.754227400, 0.724154353, 0.694647968, 0.665852249, 0.637887895, 0.610816896, 0.584710419, 0.559594095, 0.535488188, 0.512397051, 0.490320176, 0.469237238, 0.449128747, 0.429967523, 0.411725968, 0.394371122, 0.377865881, 0.362176478, 0.347267270, 0.333100915, 0.319642246, 0.306862235,
);

const STANDARD_MIN_NV: f32 = 1e-4;

const STANDARD_MIN_ROUGHNESS: f32 = 0.03;

const STANDARD_PI: f32 = 3.14159265358979;

struct DirectionalLight {
    direction: vec3<f32>,
    color: vec3<f32>,
}

struct PointLight {
    position: vec3<f32>,
    // Reference distance: c_light = c_light0 at r = r0.
    r0: f32,
    color: vec3<f32>,
    epsilon: f32,
    r_min: f32,
    r_max: f32,
}

fn add_vec3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return a + b;
}

fn diffuse_burley(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, h: vec3<f32>, base_color: vec3<f32>, rough: f32) -> vec3<f32> {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let lh = clamp(dot(l, h), 0.0, 1.0);
    let fd90 = 0.5 + 2.0 * rough * lh * lh;
    let ml = 1.0 - nl;
    let mv = 1.0 - nv;
    let wl = 1.0 + (fd90 - 1.0) * ml * ml * ml * ml * ml;
    let wv = 1.0 + (fd90 - 1.0) * mv * mv * mv * mv * mv;
    return base_color * (wl * wv);
}

fn directional_l(light: DirectionalLight, p: vec3<f32>) -> vec3<f32> {
    return -normalize(light.direction);
}

fn falloff_inverse_square(r: f32, r0: f32) -> f32 {
    let q = r0 / max(r, R_FLOOR);
    return q * q;
}

fn fresnel_dielectric_exact(v: vec3<f32>, h: vec3<f32>) -> f32 {
    let c = clamp(dot(v, h), 0.0, 1.0);
    let g = sqrt(1.25 + c * c);
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    return 0.5 * a * a * (1.0 + b * b);
}

fn fresnel_dielectric_schlick(v: vec3<f32>, h: vec3<f32>) -> f32 {
    return 0.04 + 0.96 * schlick_weight(v, h);
}

fn ggx_d(n: vec3<f32>, h: vec3<f32>, a: f32) -> f32 {
    let nh = dot(n, h);
    let c = cross(n, h);
    let k = a / (dot(c, c) + nh * nh * a * a);
    return select(0.0, k * k / STANDARD_PI, nh > 0.0);
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return towards(light.position, p);
}

fn schlick_weight(v: vec3<f32>, h: vec3<f32>) -> f32 {
    let m = 1.0 - clamp(dot(v, h), 0.0, 1.0);
    let m2 = m * m;
    return m2 * m2 * m;
}

fn standard_alpha(rough: f32) -> f32 {
    return rough * rough;
}

fn standard_half(l: vec3<f32>, v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let s = l + v;
    let len2 = dot(s, s);
    return select(n, s * inverseSqrt(len2), len2 > 1e-12);
}

fn standard_lit(v: vec3<f32>, h: vec3<f32>, base_color: vec3<f32>, metallic: f32, d: f32, vis: f32, f_dielectric: f32, diffuse: vec3<f32>, ms: vec3<f32>) -> vec3<f32> {
    let spec = STANDARD_PI * vis * d * ms;
    let f_metal = base_color + (vec3<f32>(1.0) - base_color) * schlick_weight(v, h);
    let dielectric = (1.0 - f_dielectric) * diffuse + f_dielectric * spec;
    let metal = f_metal * spec;
    return mix(dielectric, metal, vec3<f32>(metallic));
}

fn standard_multiscatter(n: vec3<f32>, v: vec3<f32>, rough: f32, base_color: vec3<f32>, metallic: f32) -> vec3<f32> {
    let e = standard_single_scatter(max(dot(n, v), 1e-4), rough);
    let f0 = mix(vec3<f32>(0.04), base_color, vec3<f32>(metallic));
    return vec3<f32>(1.0) + f0 * (1.0 / e - 1.0);
}

fn standard_nv(n: vec3<f32>, v: vec3<f32>) -> f32 {
    return max(dot(n, v), STANDARD_MIN_NV);
}

fn standard_roughness(roughness: f32) -> f32 {
    return clamp(roughness, STANDARD_MIN_ROUGHNESS, 1.0);
}

fn standard_single_scatter(nv: f32, rough: f32) -> f32 {
    let x = sqrt(clamp(nv, 1e-4, 1.0)) * 31.0;
    let y = (clamp(rough, 0.03, 1.0) - 0.03) / 0.97 * 31.0;
    let i = min(u32(x), 30u);
    let j = min(u32(y), 30u);
    let fx = x - f32(i);
    let fy = y - f32(j);
    // One value of the table, indexed four times: a backend that copies
    // a constant array into memory before indexing it copies it once.
    let e = STANDARD_ENERGY;
    let top = mix(e[j * 32u + i], e[j * 32u + i + 1u], fx);
    let bottom = mix(e[(j + 1u) * 32u + i], e[(j + 1u) * 32u + i + 1u], fx);
    return mix(top, bottom, fy);
}

fn towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn vis_hammon(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    return 0.5 / mix(2.0 * nl * nv, nl + nv, a);
}

fn vis_kelemen(l: vec3<f32>, h: vec3<f32>) -> f32 {
    let lh = dot(l, h);
    return 0.25 / max(lh * lh, 1e-8);
}

fn vis_smith_height_correlated(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let a2 = a * a;
    let gv = nl * sqrt(nv * nv * (1.0 - a2) + a2);
    let gl = nv * sqrt(nl * nl * (1.0 - a2) + a2);
    return 0.5 / (gv + gl);
}

fn vis_smith_separable(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let a2 = a * a;
    let ll = nl + sqrt(a2 + (1.0 - a2) * nl * nl);
    let vv = nv + sqrt(a2 + (1.0 - a2) * nv * nv);
    return 1.0 / (ll * vv);
}

struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec3<f32>,
}

struct Object {
    model: mat4x4<f32>,
    // Inverse transpose of `model`: normals transform by it.
    normal_matrix: mat4x4<f32>,
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// One instance's transform and normal matrix, column by column (vertex
// buffer slot 1, stepped per instance).
struct Instance {
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec4<f32>,
    @location(7) normal_1: vec4<f32>,
    @location(8) normal_2: vec4<f32>,
    @location(9) normal_3: vec4<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// x / |x|, or zero for a zero x. Scaled by its largest component first, so
// huge, tiny and denormal vectors (a normal from a scale of 1e10 or
// 1e-30) keep their direction instead of overflowing or flushing to zero
// (docs/numerics.md).
fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    let a = abs(x);
    let m = max(a.x, max(a.y, a.z));
    let y = x / select(1.0, m, m > 0.0);
    let d = dot(y, y);
    return select(vec3<f32>(0.0), y * inverseSqrt(d), d > 0.0);
}

struct MaterialParams {
    alpha: f32,
    base_color: vec3<f32>,
    emissive: vec3<f32>,
    metallic: f32,
    normal_scale: f32,
    occlusion_strength: f32,
    roughness: f32,
    glaze_features: array<vec4<u32>, 2>,
}

// Lights of kind `directional` at run time: one count per configuration, then the lights.
struct glaze_lights_directional {
    counts: array<u32, 1>,
    lights: array<DirectionalLight>,
}

// Lights of kind `point` at run time: one count per configuration, then the lights.
struct glaze_lights_point {
    counts: array<u32, 1>,
    lights: array<PointLight>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> lights_directional: glaze_lights_directional;
@group(0) @binding(2) var<storage, read> lights_point: glaze_lights_point;
@group(1) @binding(0) var<uniform> material: MaterialParams;
@group(2) @binding(0) var<uniform> object: Object;

@vertex
fn vs_main(in: VertexInput, instance: Instance) -> VertexOutput {
    let model = mat4x4<f32>(instance.model_0, instance.model_1, instance.model_2, instance.model_3);
    let normal_matrix = mat4x4<f32>(instance.normal_0, instance.normal_1, instance.normal_2, instance.normal_3);
    let world = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = glaze_unit(in.normal);
    let p = in.world_pos;
    let v = normalize(frame.eye - p);
    let node_rough = standard_roughness(material.roughness);
    let node_a = standard_alpha(node_rough);
    var node_ms: vec3<f32>;
    if (material.glaze_features[0].z == 1u) {
        node_ms = standard_multiscatter(n, v, node_rough, material.base_color, material.metallic);
    } else {
        node_ms = vec3<f32>(1.0, 1.0, 1.0);
    }
    var node_lights = vec3<f32>(0.0);
    {
        let glaze_end = lights_directional.counts[0];
        for (var glaze_i = 0u; glaze_i < glaze_end; glaze_i += 4u) {
            if (glaze_i + 0u < glaze_end) {
                let i = glaze_i + 0u;
                let light = lights_directional.lights[i];
                let l = directional_l(light, p);
                let c_light = light.color;
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 1u < glaze_end) {
                let i = glaze_i + 1u;
                let light = lights_directional.lights[i];
                let l = directional_l(light, p);
                let c_light = light.color;
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 2u < glaze_end) {
                let i = glaze_i + 2u;
                let light = lights_directional.lights[i];
                let l = directional_l(light, p);
                let c_light = light.color;
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 3u < glaze_end) {
                let i = glaze_i + 3u;
                let light = lights_directional.lights[i];
                let l = directional_l(light, p);
                let c_light = light.color;
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
        }
    }
    {
        let glaze_end = lights_point.counts[0];
        for (var glaze_i = 0u; glaze_i < glaze_end; glaze_i += 4u) {
            if (glaze_i + 0u < glaze_end) {
                let i = glaze_i + 0u;
                let light = lights_point.lights[i];
                let l = point_l(light, p);
                let c_light = light.color * falloff_inverse_square(point_distance(light, p), light.r0);
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 1u < glaze_end) {
                let i = glaze_i + 1u;
                let light = lights_point.lights[i];
                let l = point_l(light, p);
                let c_light = light.color * falloff_inverse_square(point_distance(light, p), light.r0);
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 2u < glaze_end) {
                let i = glaze_i + 2u;
                let light = lights_point.lights[i];
                let l = point_l(light, p);
                let c_light = light.color * falloff_inverse_square(point_distance(light, p), light.r0);
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 3u < glaze_end) {
                let i = glaze_i + 3u;
                let light = lights_point.lights[i];
                let l = point_l(light, p);
                let c_light = light.color * falloff_inverse_square(point_distance(light, p), light.r0);
                let node_h = standard_half(l, v, n);
                let node_d = ggx_d(n, node_h, node_a);
                var node_diffuse: vec3<f32>;
                if (material.glaze_features[0].x == 1u) {
                    node_diffuse = diffuse_burley(l, n, v, node_h, material.base_color, node_rough);
                } else {
                    node_diffuse = material.base_color;
                }
                let node_f_exact = fresnel_dielectric_exact(v, node_h);
                var node_f_dielectric: f32;
                if (material.glaze_features[0].y == 0u) {
                    node_f_dielectric = fresnel_dielectric_schlick(v, node_h);
                } else {
                    node_f_dielectric = node_f_exact;
                }
                let node_vis_kelemen = vis_kelemen(l, node_h);
                var node_vis_hammon: f32;
                if (material.glaze_features[1].y == 2u) {
                    node_vis_hammon = vis_hammon(l, n, v, node_a);
                } else {
                    node_vis_hammon = node_vis_kelemen;
                }
                var node_vis_separable: f32;
                if (material.glaze_features[1].y == 1u) {
                    node_vis_separable = vis_smith_separable(l, n, v, node_a);
                } else {
                    node_vis_separable = node_vis_hammon;
                }
                var node_vis: f32;
                if (material.glaze_features[1].y == 0u) {
                    node_vis = vis_smith_height_correlated(l, n, v, node_a);
                } else {
                    node_vis = node_vis_separable;
                }
                let node_lit = standard_lit(v, node_h, material.base_color, material.metallic, node_d, node_vis, node_f_dielectric, node_diffuse, node_ms);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
        }
    }
    let node_shaded = add_vec3(node_lights, material.emissive);
    return vec4<f32>(node_shaded, 1.0);
}
