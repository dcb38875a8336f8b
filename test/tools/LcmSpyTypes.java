// What upstream lcm-spy does to find a message's type, run headless: build its LCMTypeDatabase
// from the classpath (lcm.jar + build/lcmtypes/tp_lcmtypes.jar), look up each logged message's
// fingerprint and decode it with the class found, as lcm-spy's viewer does.
// usage: java -cp lcm.jar:tp_lcmtypes.jar LcmSpyTypes.java LOG
// prints one line per channel: CHANNEL CLASS COUNT, and for tp.haptic_state_t the q[0] of the last.
import java.io.DataInputStream;
import java.io.ByteArrayInputStream;
import java.io.EOFException;
import java.util.TreeMap;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class LcmSpyTypes {
  public static void main(String[] args) throws Exception {
    LCMTypeDatabase db = new LCMTypeDatabase();
    Log log = new Log(args[0], "r");
    TreeMap<String, String> cls = new TreeMap<>();
    TreeMap<String, Integer> count = new TreeMap<>();
    TreeMap<String, String> extra = new TreeMap<>();
    while (true) {
      Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException e) {
        break;
      }
      long fp = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
      Class<?> c = db.getClassByFingerprint(fp);
      cls.put(ev.channel, c == null ? "UNKNOWN" : c.getName());
      count.merge(ev.channel, 1, Integer::sum);
      if (c != null) {
        Object msg = c.getConstructor(byte[].class).newInstance((Object) ev.data);
        if (c.getName().equals("tp.haptic_state_t")) {
          double[] q = (double[]) c.getField("q").get(msg);
          extra.put(ev.channel, "q0=" + q[0]);
        }
      }
    }
    for (String ch : cls.keySet())
      System.out.println(ch + " " + cls.get(ch) + " " + count.get(ch) + " " + extra.getOrDefault(ch, ""));
  }
}
